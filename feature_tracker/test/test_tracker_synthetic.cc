// FeatureTracker on rendered frames with known geometry: a textured room (wall, box, floor) seen
// by the real EuRoC camera (with its distortion) moving sideways, forwards and turning, plus an
// independently moving board. Tracked points must follow the true projections; features on the
// moving board break the epipolar geometry and must be rejected by the RANSAC.
#include <camera_model/camera.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "euroc_images.h"
#include "feature_tracker/feature_tracker.h"
#include "synthetic_scene.h"

namespace feature_tracker {
namespace {

using testing::CameraPose;
using testing::SurfaceHit;
using testing::SyntheticScene;
using testing::TexturedPlane;

const std::string kEurocConfig = std::string(VINS_REPO_DIR) + "/config/euroc/euroc_config.yaml";
constexpr int kFrames = 20;
constexpr double kFramePeriod = 0.05;

cv::Mat loadTexture(const std::string& path, bool flip) {
  cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (grey.empty()) return grey;
  if (flip) cv::flip(grey, grey, -1);
  cv::Mat texture;
  grey.convertTo(texture, CV_32F);
  // Slight blur: the renderer samples the texture once per pixel; this avoids aliasing.
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 0.7);
  return texture;
}

CameraPose poseAt(int frame) {
  CameraPose pose;
  pose.R_wc = (Eigen::AngleAxisd(0.005 * frame, Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(-0.002 * frame, Eigen::Vector3d::UnitX()))
                  .toRotationMatrix();
  pose.t_wc = Eigen::Vector3d(0.02, 0.003, 0.01) * frame;
  return pose;
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return -1.0;
  const size_t k = std::min(values.size() - 1, static_cast<size_t>(q * values.size()));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

struct FeatureTruth {
  Eigen::Vector3d point;  // world point at the detection frame
  int plane = -1;
  bool interior = false;  // not within a few pixels of another surface at detection
};

class SyntheticTracking : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto images = testing::listEurocImages();
    if (images.size() < 95) GTEST_SKIP() << "EuRoC images missing (used as textures)";
    params_ = loadTrackerParams(kEurocConfig);
    params_.freq = 0.0;
    scene_ = std::make_unique<SyntheticScene>(params_.camera);

    TexturedPlane wall;  // z = 6 m, facing the camera
    wall.origin = Eigen::Vector3d(0, 0, 6);
    wall.texture = loadTexture(images[0].path, false);
    wall.texels_per_metre = 90;
    scene_->addPlane(wall);

    TexturedPlane box = wall;  // a box face 3 m away on the left
    box.origin = Eigen::Vector3d(-1.25, 0, 3);
    box.half_u = 0.95;
    box.half_v = 1.5;
    box.texture = loadTexture(images[60].path, true);
    box.texels_per_metre = 150;
    scene_->addPlane(box);

    TexturedPlane floor;  // y = 1.2 m below the camera
    floor.origin = Eigen::Vector3d(0, 1.2, 0);
    floor.axis_u = Eigen::Vector3d::UnitX();
    floor.axis_v = Eigen::Vector3d::UnitZ();
    floor.texture = loadTexture(images[30].path, true);
    floor.texels_per_metre = 120;
    scene_->addPlane(floor);

    TexturedPlane board = wall;  // 2.5 m away, upper right, sliding down on its own
    board.origin = Eigen::Vector3d(0.7, -0.5, 2.5);
    board.half_u = 0.4;
    board.half_v = 0.4;
    board.texture = loadTexture(images[90].path, false);
    board.texels_per_metre = 150;
    board.velocity_per_frame = Eigen::Vector3d(0, 0.02, 0);
    moving_board_ = scene_->addPlane(board);
  }

  // Where the feature was detected: ray cast at the detection frame.
  FeatureTruth truthAt(int frame, const cv::Point2f& pixel) const {
    FeatureTruth truth;
    SurfaceHit hit;
    if (!scene_->castPixel(poseAt(frame), frame, Eigen::Vector2d(pixel.x, pixel.y), hit)) {
      return truth;
    }
    truth.point = hit.point;
    truth.plane = hit.plane;
    truth.interior = true;
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(6, 0), Eigen::Vector2d(-6, 0),
                                    Eigen::Vector2d(0, 6), Eigen::Vector2d(0, -6)}) {
      SurfaceHit near;
      if (!scene_->castPixel(poseAt(frame), frame, Eigen::Vector2d(pixel.x, pixel.y) + d, near) ||
          near.plane != hit.plane) {
        truth.interior = false;
      }
    }
    return truth;
  }

  TrackerParams params_;
  std::unique_ptr<SyntheticScene> scene_;
  int moving_board_ = -1;
};

TEST_F(SyntheticTracking, TracksFollowTrueProjectionsAndMovingBoardIsRejected) {
  FeatureTracker tracker(params_);
  std::map<int, FeatureTruth> truth;
  std::map<int, cv::Point2f> previous_frame;  // id -> pixel in the previous published frame
  std::vector<double> errors;
  int static_continuing = 0, static_kept = 0;
  int board_continuing = 0, board_kept = 0, rejected_by_fundamental = 0;
  for (int k = 0; k < kFrames; ++k) {
    const cv::Mat image = scene_->render(poseAt(k), k, 1.0);
    const FrameResult r = tracker.processImage(image, 10.0 + k * kFramePeriod);
    if (k == 0) {
      ASSERT_EQ(r.status, FrameStatus::kFirstFrame);
      continue;
    }
    ASSERT_EQ(r.status, FrameStatus::kPublished);
    rejected_by_fundamental += r.stats.rejected_by_fundamental;
    std::map<int, cv::Point2f> this_frame;
    for (const Feature& f : r.features) {
      this_frame[f.id] = f.pixel;
      if (!truth.count(f.id)) {
        // New now, or (frame 1) detected in the unpublished first frame at previous_pixel.
        truth[f.id] = f.track_length == 1 ? truthAt(k, f.pixel) : truthAt(k - 1, f.previous_pixel);
        continue;
      }
      const FeatureTruth& t = truth[f.id];
      if (t.plane < 0 || t.plane == moving_board_ || !t.interior) continue;
      Eigen::Vector2d expected;
      if (!scene_->isVisible(poseAt(k), k, t.point, t.plane, expected)) continue;
      errors.push_back((Eigen::Vector2d(f.pixel.x, f.pixel.y) - expected).norm());
    }
    // Of the interior features seen last frame and still visible now, which survived?
    for (const auto& [id, pixel] : previous_frame) {
      const FeatureTruth& t = truth[id];
      if (t.plane < 0 || !t.interior) continue;
      const bool survived = this_frame.count(id) > 0;
      if (t.plane == moving_board_) {
        ++board_continuing;
        board_kept += survived ? 1 : 0;
      } else {
        Eigen::Vector2d expected;
        if (!scene_->isVisible(poseAt(k), k, t.point, t.plane, expected)) continue;
        if (expected.x() < 3 || expected.y() < 3 || expected.x() > 748 || expected.y() > 476) {
          continue;  // leaving the image
        }
        ++static_continuing;
        static_kept += survived ? 1 : 0;
      }
    }
    previous_frame = std::move(this_frame);
  }
  const double median = percentile(errors, 0.5);
  const double p90 = percentile(errors, 0.9);
  const double static_survival = static_cast<double>(static_kept) / std::max(1, static_continuing);
  const double board_escape = static_cast<double>(board_kept) / std::max(1, board_continuing);
  std::printf("  figure: median tracking error vs true projection = %.3f px over %zu "
              "observations (threshold 0.5)\n", median, errors.size());
  std::printf("  figure: 90th percentile tracking error = %.3f px (threshold 1.5)\n", p90);
  std::printf("  figure: static features surviving each frame = %.4f of %d (threshold 0.95)\n",
              static_survival, static_continuing);
  std::printf("  figure: moving-board features escaping the RANSAC = %.4f of %d (threshold "
              "0.05)\n", board_escape, board_continuing);
  std::printf("  figure: features rejected by the fundamental test = %d (threshold >= %d)\n",
              rejected_by_fundamental, board_continuing - board_kept);
  EXPECT_GT(errors.size(), 1000u);
  EXPECT_LT(median, 0.5);
  EXPECT_LT(p90, 1.5);
  EXPECT_GE(static_survival, 0.95);
  EXPECT_GE(board_continuing, 20);
  EXPECT_LE(board_escape, 0.05);
  // The board features disappeared through the RANSAC, not through lost optical flow.
  EXPECT_GE(rejected_by_fundamental, board_continuing - board_kept);
}

// Fast turn: about 23 px of image motion per 20 Hz image, 46 px per published interval.
CameraPose fastPoseAt(int frame) {
  CameraPose pose;
  pose.R_wc = Eigen::AngleAxisd(0.05 * frame, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return pose;
}

struct SkippingRun {
  std::map<FrameStatus, int> statuses;
  std::map<std::pair<int, int>, cv::Point2f> published;  // (image, id) -> pixel
};

// kFrames 20 Hz images at freq 10 along `pose_at`.
SkippingRun runAtTenHertz(TrackerParams params, const SyntheticScene& scene,
                          CameraPose (*pose_at)(int), bool track_every_image) {
  params.freq = 10.0;
  params.track_every_image = track_every_image;
  FeatureTracker tracker(params);
  SkippingRun run;
  for (int k = 0; k < kFrames; ++k) {
    const FrameResult r = tracker.processImage(scene.render(pose_at(k), k, 1.0),
                                               10.0 + k * kFramePeriod);
    ++run.statuses[r.status];
    for (const Feature& f : r.features) run.published[{k, f.id}] = f.pixel;
  }
  return run;
}

TEST_F(SyntheticTracking, SlowMotionSkipsUnpublishedImagesWithTheSameTracks) {
  SkippingRun every = runAtTenHertz(params_, *scene_, poseAt, true);
  SkippingRun skipping = runAtTenHertz(params_, *scene_, poseAt, false);
  EXPECT_EQ(every.statuses[FrameStatus::kSkipped], 0);
  EXPECT_EQ(every.statuses.at(FrameStatus::kPublished),
            skipping.statuses.at(FrameStatus::kPublished));
  // The first unpublished image comes before any motion is measured: it is tracked.
  const int skipped = skipping.statuses[FrameStatus::kSkipped];
  const int tracked_only = skipping.statuses[FrameStatus::kTrackedOnly];
  // Tracking from two images back lands where tracking through the middle image does.
  std::vector<double> differences;
  for (const auto& [key, pixel] : skipping.published) {
    const auto found = every.published.find(key);
    if (found == every.published.end()) continue;
    differences.push_back(cv::norm(pixel - found->second));
  }
  const double median = percentile(differences, 0.5);
  std::printf("  figure: slow motion, unpublished images skipped = %d, tracked = %d "
              "(threshold skipped >= %d)\n", skipped, tracked_only, kFrames / 2 - 2);
  std::printf("  figure: median distance of skipping tracks to every-image tracks = %.3f px "
              "over %zu features (threshold 0.25)\n", median, differences.size());
  EXPECT_GE(skipped, kFrames / 2 - 2);
  EXPECT_LE(tracked_only, 1);
  EXPECT_GT(differences.size(), 500u);
  EXPECT_LT(median, 0.25);
}

TEST_F(SyntheticTracking, FastMotionTracksEveryImage) {
  SkippingRun run = runAtTenHertz(params_, *scene_, fastPoseAt, false);
  const int tracked_only = run.statuses[FrameStatus::kTrackedOnly];
  std::printf("  figure: fast motion, unpublished images skipped = %d, tracked = %d "
              "(threshold 0 skipped)\n", run.statuses[FrameStatus::kSkipped], tracked_only);
  EXPECT_EQ(run.statuses[FrameStatus::kSkipped], 0);
  EXPECT_GE(tracked_only, kFrames / 2 - 1);
}

}  // namespace
}  // namespace feature_tracker
