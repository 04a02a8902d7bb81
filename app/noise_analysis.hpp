// `gyrocal noise`'s analysis of a still record, also used by the header export for a session's
// static steps.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "io/formats/noise_export.hpp"

namespace gyrocal {

// --taus: octave, decade, all, or a comma-separated list of taus in seconds.
Result<std::vector<int64_t>> parse_taus(const std::string& text, int64_t n, double rate_hz);

// Reads the record, computes every axis's Allan curve and noise terms (the axes in parallel).
Result<NoiseReport> analyse_noise_file(const std::string& file, std::optional<double> rate_hz,
                                       const std::string& taus);

}  // namespace gyrocal
