#include "feature_tracker/tracker_params.h"

#include <camera_model/config_file.h>

#include "feature_tracker/field_of_view_mask.h"

#include <fstream>
#include <sstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace feature_tracker {
namespace {

// Generous upper bounds: they only catch typos (an extra zero), not tuning choices.
constexpr int kMaxFeatureCount = 100000;
constexpr int kMaxImageSide = 100000;

double positiveDouble(const camera_model::ConfigFile& config, const std::string& key) {
  const double value = config.getDouble(key);
  if (value <= 0.0) config.fail(key, "must be > 0, got " + std::to_string(value));
  return value;
}

cv::Mat loadFisheyeMask(const camera_model::ConfigFile& config, const std::string& mask_path,
                        int width, int height) {
  const cv::Mat raw = cv::imread(mask_path, cv::IMREAD_GRAYSCALE);
  if (raw.empty()) {
    config.fail("fisheye", "fisheye: 1 but the mask '" + mask_path + "' is not a readable image");
  }
  if (raw.cols != width || raw.rows != height) {
    config.fail("fisheye", "mask '" + mask_path + "' is " + std::to_string(raw.cols) + "x" +
                               std::to_string(raw.rows) + ", the images are " +
                               std::to_string(width) + "x" + std::to_string(height));
  }
  // The mask is a JPEG: binarize so compression noise near 0 does not leak in.
  cv::Mat mask;
  cv::threshold(raw, mask, 127, 255, cv::THRESH_BINARY);
  return mask;
}

}  // namespace

TrackerParams loadTrackerParams(const std::string& config_path, const std::string& vins_folder) {
  const camera_model::ConfigFile config(config_path);
  TrackerParams params;
  params.image_topic = config.getString("image_topic");
  if (params.image_topic.empty()) config.fail("image_topic", "must not be empty");
  params.max_cnt = config.getIntInRange("max_cnt", 1, kMaxFeatureCount);
  params.min_dist = config.getIntInRange("min_dist", 0, kMaxImageSide);
  params.freq = config.getDoubleInRange("freq", 0.0, 1e6);
  params.track_every_image = config.getBool("track_every_image", false);
  params.f_threshold = positiveDouble(config, "F_threshold");
  params.show_track = config.getBool("show_track");
  params.equalize = config.getBool("equalize");
  params.fisheye = config.getBool("fisheye");
  params.image_width = config.getIntInRange("image_width", 1, kMaxImageSide);
  params.image_height = config.getIntInRange("image_height", 1, kMaxImageSide);

  params.camera = camera_model::loadCameraFromYaml(config_path);
  if (params.camera->imageWidth() != params.image_width ||
      params.camera->imageHeight() != params.image_height) {
    config.fail("image_width", "the camera model reports a different image size");
  }

  if (params.fisheye) {
    // Where the original looks; a user's own mask there wins over the generated one.
    if (!vins_folder.empty()) params.fisheye_mask_path = vins_folder + "/config/fisheye_mask.jpg";
    if (!params.fisheye_mask_path.empty() && std::ifstream(params.fisheye_mask_path).good()) {
      params.fisheye_mask = loadFisheyeMask(config, params.fisheye_mask_path, params.image_width,
                                            params.image_height);
      params.fisheye_mask_origin = "fisheye mask read from '" + params.fisheye_mask_path + "'";
    } else {
      FieldOfViewMaskOptions options;
      // Optional (not in the original): how far off the optical axis features may be tracked.
      options.max_angle_deg = config.getDouble("fisheye_mask_angle", options.max_angle_deg);
      if (!(options.max_angle_deg >= 10.0 && options.max_angle_deg <= 180.0)) {
        config.fail("fisheye_mask_angle", "must be between 10 and 180 deg");
      }
      params.fisheye_mask = makeFieldOfViewMask(*params.camera, options);
      const double open_percent =
          100.0 * cv::countNonZero(params.fisheye_mask) / params.fisheye_mask.total();
      std::ostringstream origin;
      origin.precision(3);
      origin << "fisheye mask generated from the camera model ("
             << camera_model::modelTypeToString(params.camera->modelType()) << ", rays within "
             << options.max_angle_deg << " deg of the axis, " << options.border_px
             << " px border: " << open_percent << "% of the pixels open), as "
             << (params.fisheye_mask_path.empty() ? std::string("no vins_folder is given")
                                                  : "'" + params.fisheye_mask_path + "' is absent");
      params.fisheye_mask_origin = origin.str();
      params.fisheye_mask_path.clear();
    }
  }
  return params;
}

}  // namespace feature_tracker
