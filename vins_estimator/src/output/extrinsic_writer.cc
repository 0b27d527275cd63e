#include "vins_estimator/output/extrinsic_writer.h"

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>

namespace vins_estimator {

void writeExtrinsic(const std::string& path, const Eigen::Matrix3d& R_bc,
                    const Eigen::Vector3d& t_bc) {
  cv::Mat rotation, translation;
  cv::eigen2cv(R_bc, rotation);
  cv::eigen2cv(t_bc, translation);
  try {
    cv::FileStorage storage(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!storage.isOpened()) {
      throw std::runtime_error("cannot open the extrinsic file '" + path + "' for writing");
    }
    storage << "extrinsicRotation" << rotation << "extrinsicTranslation" << translation;
    storage.release();
  } catch (const cv::Exception& e) {
    throw std::runtime_error("writing the extrinsic file '" + path + "' failed: " + e.what());
  }
}

}  // namespace vins_estimator
