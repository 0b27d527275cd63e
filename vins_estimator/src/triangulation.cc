#include "vins_estimator/triangulation.h"

#include <Eigen/SVD>
#include <cmath>

namespace vins_estimator {

std::optional<Eigen::Vector3d> triangulateDlt(const std::vector<TriangulationView>& views) {
  if (views.size() < 2) return std::nullopt;
  Eigen::MatrixXd A(3 * views.size(), 4);
  for (size_t i = 0; i < views.size(); ++i) {
    const TriangulationView& view = views[i];
    const double ray_norm = view.ray.norm();
    if (!view.R_cw.allFinite() || !view.t_cw.allFinite() || !std::isfinite(ray_norm) ||
        ray_norm < 1e-12) {
      return std::nullopt;
    }
    const Eigen::Vector3d r = view.ray / ray_norm;
    Eigen::Matrix<double, 3, 4> P;
    P << view.R_cw, view.t_cw;
    Eigen::Matrix3d r_cross;
    r_cross << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
    A.middleRows<3>(3 * i) = r_cross * P;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  // A 2-D null space (e.g. every view from the same centre) leaves the depth undetermined.
  const Eigen::VectorXd& sv = svd.singularValues();
  if (!(sv(2) > 1e-12 * sv(0))) return std::nullopt;
  const Eigen::Vector4d X = svd.matrixV().col(3);
  // A homogeneous scale near zero means the rays are (nearly) parallel: the point is at infinity.
  if (!X.allFinite() || std::abs(X(3)) < 1e-12 * X.head<3>().norm()) return std::nullopt;
  return Eigen::Vector3d(X.head<3>() / X(3));
}

}  // namespace vins_estimator
