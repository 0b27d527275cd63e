#include "vins_estimator/initial/gravity_aligned_world.h"

#include "vins_estimator/feature_manager.h"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace vins_estimator {

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

Eigen::Matrix3d gravityAlignedRotation(const Eigen::Vector3d& gravity_c0,
                                       const Eigen::Matrix3d& R_c0_b0) {
  if (!gravity_c0.allFinite() || gravity_c0.norm() < 1e-9) {
    throw std::invalid_argument("gravityAlignedRotation: gravity must be finite and non-zero");
  }
  const Eigen::Matrix3d tilt =
      Eigen::Quaterniond::FromTwoVectors(gravity_c0.normalized(), Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  // A rotation about z keeps gravity on z: use it to zero the first body's yaw.
  const double yaw = yawOf(tilt * R_c0_b0);
  return Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
}

WorldWindow alignWindowToWorld(const std::vector<AlignmentFrame>& frames,
                               const AlignmentResult& alignment, const Eigen::Vector3d& t_bc,
                               FeatureManager* features) {
  if (!alignment.success) {
    throw std::invalid_argument("alignWindowToWorld: the alignment did not succeed (" +
                                alignment.reason + ")");
  }
  if (frames.empty() || alignment.velocities_body.size() != frames.size()) {
    throw std::invalid_argument("alignWindowToWorld: " + std::to_string(frames.size()) +
                                " frames but " +
                                std::to_string(alignment.velocities_body.size()) + " velocities");
  }
  WorldWindow world;
  world.R_w_c0 = gravityAlignedRotation(alignment.gravity_c0, frames[0].R_c0_b);
  world.gravity_w = world.R_w_c0 * alignment.gravity_c0;
  const double s = alignment.scale;
  auto body_position_c0 = [&](const AlignmentFrame& f) -> Eigen::Vector3d {
    return s * f.p_c0_c - f.R_c0_b * t_bc;
  };
  const Eigen::Vector3d origin = body_position_c0(frames[0]);
  for (size_t k = 0; k < frames.size(); ++k) {
    world.R_wb.push_back(world.R_w_c0 * frames[k].R_c0_b);
    world.p_wb.push_back(world.R_w_c0 * (body_position_c0(frames[k]) - origin));
    world.v_wb.push_back(world.R_w_c0 * frames[k].R_c0_b * alignment.velocities_body[k]);
  }
  if (features != nullptr) features->scaleDepths(s);
  return world;
}

}  // namespace vins_estimator
