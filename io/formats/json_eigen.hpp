// Eigen's small vectors and matrices as JSON arrays, the one shape every document gyrocal
// writes uses for them: [x, y, z] and rows of three.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace gyrocal {

inline nlohmann::json json_vec3(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v[0], v[1], v[2]});
}

inline nlohmann::json json_mat3(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(nlohmann::json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}

}  // namespace gyrocal
