#include "core/model/axis.hpp"

namespace gyrocal {

Eigen::Vector3d SignedAxis::unit() const {
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  e[index] = sign;
  return e;
}

std::string SignedAxis::name() const {
  std::string s = sign < 0 ? "-" : "";
  s += kAxisNames[index];
  return s;
}

std::optional<SignedAxis> parse_axis(std::string_view text) {
  SignedAxis axis;
  if (!text.empty() && (text.front() == '-' || text.front() == '+')) {
    axis.sign = text.front() == '-' ? -1 : 1;
    text.remove_prefix(1);
  }
  if (text.size() != 1) return std::nullopt;
  switch (text.front()) {
    case 'x':
    case 'X':
      axis.index = 0;
      break;
    case 'y':
    case 'Y':
      axis.index = 1;
      break;
    case 'z':
    case 'Z':
      axis.index = 2;
      break;
    default:
      return std::nullopt;
  }
  return axis;
}

}  // namespace gyrocal
