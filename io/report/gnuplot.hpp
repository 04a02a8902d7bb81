// Plots are drawn by gnuplot (Debian's gnuplot-nox), run as a program: a script in, an SVG
// document out. docs/report.md says why gnuplot rather than a plotting library linked in.
#pragma once

#include <string>

#include "core/base/result.hpp"

namespace gyrocal {

// Runs `script` (which must `set terminal svg` and leave `set output` to standard output) and
// returns the SVG it writes. Errors carry gnuplot's own message, or say how to install it.
Result<std::string> gnuplot_svg(const std::string& script);

// A string as a gnuplot string literal: in double quotes, with \, " and newlines escaped.
std::string gnuplot_quoted(const std::string& text);

}  // namespace gyrocal
