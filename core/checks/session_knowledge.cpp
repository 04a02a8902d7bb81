#include "core/checks/session_knowledge.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "core/base/units.hpp"

namespace gyrocal {

namespace {

std::optional<AccelCorrection> fit_once(
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& up_and_gravity_g) {
  const auto n = static_cast<Eigen::Index>(up_and_gravity_g.size());
  if (n < kMinCorrectionPoses) return std::nullopt;
  Eigen::MatrixXd x(n, 4), y(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& [u, a] = up_and_gravity_g[static_cast<size_t>(i)];
    x.row(i) << u.transpose(), 1;
    y.row(i) = a.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(x, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  if (!(s[3] > 1e-3 * s[0])) return std::nullopt;  // the poses do not tell gains from offsets
  const Eigen::MatrixXd beta = svd.solve(y);       // 4 × 3: [Aᵀ; bᵀ]
  const Eigen::Matrix3d a = beta.topRows<3>().transpose();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
  if (!lu.isInvertible()) return std::nullopt;
  AccelCorrection c;
  c.inverse_gain = lu.inverse();
  c.offset_g = beta.row(3).transpose();
  c.poses = static_cast<int>(n);
  if (!c.inverse_gain.allFinite() || !c.offset_g.allFinite()) return std::nullopt;
  return c;
}

}  // namespace

std::optional<AccelCorrection> fit_accel_correction(
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> poses) {
  // A pose that sits off the others' fit by more than kOutlierDeg of tilt is not where its step
  // says (a cube misplaced by less than the live check sees): left out, worst first.
  for (;;) {
    auto c = fit_once(poses);
    if (!c) return c;
    size_t worst = poses.size();
    double worst_deg = kOutlierDeg;
    for (size_t i = 0; i < poses.size(); ++i) {
      const Eigen::Vector3d g = c->apply(poses[i].second).normalized();
      const double deg =
          std::atan2(g.cross(poses[i].first).norm(), g.dot(poses[i].first)) * kDegPerRad;
      if (deg > worst_deg) {
        worst_deg = deg;
        worst = i;
      }
    }
    if (worst == poses.size()) return c;
    poses.erase(poses.begin() + static_cast<std::ptrdiff_t>(worst));
  }
}

}  // namespace gyrocal
