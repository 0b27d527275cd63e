// Saves the estimated camera-IMU extrinsic to extrinsic_parameter.csv the way the original does:
// despite the extension, an OpenCV FileStorage YAML with the config's own keys
// `extrinsicRotation` (R_bc, 3x3, row-major data) and `extrinsicTranslation` (t_bc, 3x1), so the
// calibrated values can be pasted into (or read like) a config file.
#pragma once

#include <Eigen/Core>
#include <string>

namespace vins_estimator {

// Rewrites `path` with R_bc and t_bc. Throws std::runtime_error naming the path when it cannot
// be written.
void writeExtrinsic(const std::string& path, const Eigen::Matrix3d& R_bc,
                    const Eigen::Vector3d& t_bc);

}  // namespace vins_estimator
