// Signed sensor axes: "x", "y", "z" and their negatives "-x", "-y", "-z". A negated axis is the
// cube turned over, so plans can flip any step.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>

#include "core/base/units.hpp"

namespace gyrocal {

struct SignedAxis {
  int index = 0;  // 0 = x, 1 = y, 2 = z
  int sign = 1;   // +1 or -1

  Eigen::Vector3d unit() const;
  std::string name() const;  // "x", "-z", ...
  bool parallel_to(const SignedAxis& other) const { return index == other.index; }
  bool operator==(const SignedAxis&) const = default;
};

// Parses "x", "+y", "-z" (case-insensitive). Empty on anything else.
std::optional<SignedAxis> parse_axis(std::string_view text);

}  // namespace gyrocal
