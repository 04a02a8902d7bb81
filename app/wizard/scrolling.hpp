// A screen taller than the terminal: its status area and key line (the fixed rows) stay at the
// bottom, the rest scrolls above them, with a hint where there is room for one.
#pragma once

#include "app/wizard/wizard_view.hpp"

namespace gyrocal {

// The part of `screen` a `width`×`height` terminal shows, `scroll` rows down its body;
// `scroll` is held within the body (0 when the screen fits).
Drawing scrolled(const Drawing& screen, int& scroll, int width, int height, bool utf8);

}  // namespace gyrocal
