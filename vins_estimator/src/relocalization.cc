#include "vins_estimator/relocalization.h"

#include <cmath>

#include "vins_estimator/initial/gravity_aligned_world.h"

namespace vins_estimator {

double wrapAngle(double angle) {
  angle = std::remainder(angle, 2.0 * M_PI);  // [-pi, pi]
  return angle <= -M_PI ? angle + 2.0 * M_PI : angle;
}

RelocalizationResult relocalizationResult(const RelocalizationRequest& request,
                                          const Eigen::Vector3d& p_cur,
                                          const Eigen::Quaterniond& q_cur,
                                          const Eigen::Vector3d& p_old_vio,
                                          const Eigen::Quaterniond& q_old_vio, int matches_used) {
  RelocalizationResult r;
  r.timestamp = request.timestamp;
  r.keyframe_index = request.keyframe_index;
  r.matches_used = matches_used;
  const Eigen::Quaterniond q_old = q_old_vio.normalized(), q_now = q_cur.normalized();
  r.relative_q = (q_old.conjugate() * q_now).normalized();
  r.relative_t = q_old.conjugate() * (p_cur - p_old_vio);
  r.relative_yaw = wrapAngle(yawOf(q_now.toRotationMatrix()) - yawOf(q_old.toRotationMatrix()));
  const double drift_yaw = wrapAngle(yawOf(request.old_q.normalized().toRotationMatrix()) -
                                     yawOf(q_old.toRotationMatrix()));
  r.drift_q = Eigen::Quaterniond(Eigen::AngleAxisd(drift_yaw, Eigen::Vector3d::UnitZ()));
  r.drift_t = request.old_p - r.drift_q * p_old_vio;
  return r;
}

}  // namespace vins_estimator
