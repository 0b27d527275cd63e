// FeatureTracker on bad input: wrong size, empty, wrong type, bad or repeated or out-of-order
// time stamps are skipped without touching the state; a jump in time restarts tracking.
#include "feature_tracker/feature_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "euroc_images.h"

namespace feature_tracker {
namespace {

const std::string kEurocConfig = std::string(VINS_REPO_DIR) + "/config/euroc/euroc_config.yaml";

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto images = testing::listEurocImages();
    if (images.size() < 10) GTEST_SKIP() << "EuRoC images missing under " << testing::eurocCam0Dir();
    for (size_t k = 0; k < 10; ++k) {
      images_.push_back(cv::imread(images[k].path, cv::IMREAD_GRAYSCALE));
      ASSERT_FALSE(images_.back().empty());
    }
    params_ = loadTrackerParams(kEurocConfig);
    params_.freq = 0.0;
  }
  std::vector<cv::Mat> images_;
  TrackerParams params_;
};

TEST_F(BadInput, BadImagesAreSkippedAndTrackingGoesOn) {
  FeatureTracker tracker(params_);
  const double t0 = 100.0, dt = 0.05;
  ASSERT_EQ(tracker.processImage(images_[0], t0).status, FrameStatus::kFirstFrame);
  ASSERT_EQ(tracker.processImage(images_[1], t0 + dt).status, FrameStatus::kPublished);
  const size_t tracked = tracker.trackedCount();

  cv::Mat colour;
  cv::cvtColor(images_[2], colour, cv::COLOR_GRAY2BGR);
  cv::Mat deep;
  images_[2].convertTo(deep, CV_16U, 256.0);
  cv::Mat small;
  cv::resize(images_[2], small, cv::Size(640, 480));
  struct Case {
    cv::Mat image;
    double t;
    FrameStatus expected;
  };
  const std::vector<Case> cases = {
      {cv::Mat(), t0 + 2 * dt, FrameStatus::kRejectedEmpty},
      {small, t0 + 2 * dt, FrameStatus::kRejectedWrongSize},
      {images_[2].t(), t0 + 2 * dt, FrameStatus::kRejectedWrongSize},
      {colour, t0 + 2 * dt, FrameStatus::kRejectedWrongType},
      {deep, t0 + 2 * dt, FrameStatus::kRejectedWrongType},
      {images_[2], std::nan(""), FrameStatus::kRejectedBadTimestamp},
      {images_[2], INFINITY, FrameStatus::kRejectedBadTimestamp},
      {images_[2], t0 + dt, FrameStatus::kRejectedRepeatedTimestamp},
      {images_[2], t0 + 0.5 * dt, FrameStatus::kRejectedOutOfOrder},
      {images_[2], t0 + dt - 0.9, FrameStatus::kRejectedOutOfOrder},
  };
  int skipped = 0;
  for (const Case& c : cases) {
    const FrameResult r = tracker.processImage(c.image, c.t);
    std::printf("  error: %s: %s\n", frameStatusName(r.status), r.message.c_str());
    EXPECT_EQ(r.status, c.expected) << frameStatusName(r.status);
    EXPECT_TRUE(isRejected(r.status));
    EXPECT_FALSE(r.restarted);
    EXPECT_TRUE(r.features.empty());
    EXPECT_FALSE(r.message.empty());
    EXPECT_EQ(tracker.trackedCount(), tracked);
    skipped += r.status == c.expected ? 1 : 0;
  }
  std::printf("  figure: bad frames skipped with the expected status = %d/%zu (threshold %zu)\n",
              skipped, cases.size(), cases.size());
  // Tracking continues as if the bad frames never came.
  const FrameResult next = tracker.processImage(images_[2], t0 + 2 * dt);
  EXPECT_EQ(next.status, FrameStatus::kPublished);
  int continued = 0;
  for (const Feature& f : next.features) continued += f.track_length >= 3 ? 1 : 0;
  std::printf("  figure: features tracked through the bad frames = %d (threshold 100)\n",
              continued);
  EXPECT_GE(continued, 100);
}

TEST_F(BadInput, TimeJumpsRestartTracking) {
  FeatureTracker tracker(params_);
  double t = 50.0;
  int max_id = -1;
  auto run = [&](const cv::Mat& image, double stamp) {
    const FrameResult r = tracker.processImage(image, stamp);
    for (const Feature& f : r.features) max_id = std::max(max_id, f.id);
    return r;
  };
  run(images_[0], t);
  for (int k = 1; k < 4; ++k) EXPECT_EQ(run(images_[k], t += 0.05).status, FrameStatus::kPublished);

  // A gap of exactly 1 s is still the same stream.
  FrameResult r = run(images_[4], t += 1.0);
  EXPECT_FALSE(r.restarted);
  EXPECT_EQ(r.status, FrameStatus::kPublished);

  struct Jump {
    const char* what;
    double new_time;
  };
  const std::vector<Jump> jumps = {{"forward gap of 1.5 s", t + 1.5},
                                   {"backwards by 10 s", t + 1.5 - 10.0}};
  int restarts = 0;
  for (const Jump& jump : jumps) {
    const int max_id_before = max_id;
    r = run(images_[5], jump.new_time);
    std::printf("  error: %s: %s\n", jump.what, r.message.c_str());
    // Forward: the same stream goes on with new tracks; backwards: a new stream.
    const bool backwards = jump.new_time < t;
    EXPECT_EQ(r.restarted, backwards) << jump.what;
    EXPECT_EQ(r.tracks_reset, !backwards) << jump.what;
    EXPECT_EQ(r.status, FrameStatus::kFirstFrame) << jump.what;
    // The new track's first frame is published: every feature new to it.
    EXPECT_GT(r.features.size(), 100u) << jump.what;
    for (const Feature& f : r.features) {
      EXPECT_EQ(f.track_length, 1);
      EXPECT_GT(f.id, max_id_before) << jump.what;
    }
    restarts += (r.restarted || r.tracks_reset) ? 1 : 0;
    t = jump.new_time;
    // The new track: every feature is new to it, ids keep increasing.
    r = run(images_[6], t += 0.05);
    ASSERT_EQ(r.status, FrameStatus::kPublished);
    EXPECT_FALSE(r.restarted);
    int min_id = 1 << 30;
    for (const Feature& f : r.features) {
      min_id = std::min(min_id, f.id);
      EXPECT_LE(f.track_length, 2);
    }
    EXPECT_GT(min_id, max_id_before) << jump.what;
    EXPECT_GT(r.features.size(), 100u);
  }
  std::printf("  figure: time jumps that restarted tracking = %d/%zu (threshold %zu)\n", restarts,
              jumps.size(), jumps.size());
}

TEST_F(BadInput, BlankAndNoiseImagesDoNotBreakTracking) {
  FeatureTracker tracker(params_);
  const cv::Mat black(480, 752, CV_8UC1, cv::Scalar(0));
  cv::Mat noise(480, 752, CV_8UC1);
  cv::randu(noise, 0, 256);
  double t = 10.0;
  EXPECT_EQ(tracker.processImage(black, t).status, FrameStatus::kFirstFrame);
  EXPECT_EQ(tracker.trackedCount(), 0u);
  FrameResult r = tracker.processImage(black, t += 0.05);
  EXPECT_EQ(r.status, FrameStatus::kPublished);
  EXPECT_TRUE(r.features.empty());
  r = tracker.processImage(noise, t += 0.05);
  EXPECT_EQ(r.status, FrameStatus::kPublished);
  r = tracker.processImage(images_[0], t += 0.05);
  EXPECT_EQ(r.status, FrameStatus::kPublished);
  r = tracker.processImage(images_[1], t += 0.05);
  std::printf("  figure: features after black and noise frames = %zu (threshold 100)\n",
              r.features.size());
  EXPECT_GE(r.features.size(), 100u);
}

TEST(TrackerConstruction, RejectsInconsistentParameters) {
  TrackerParams p = loadTrackerParams(kEurocConfig);
  TrackerParams no_camera = p;
  no_camera.camera.reset();
  EXPECT_THROW(FeatureTracker{no_camera}, std::invalid_argument);
  TrackerParams wrong_size = p;
  wrong_size.image_width = 640;
  EXPECT_THROW(FeatureTracker{wrong_size}, std::invalid_argument);
  TrackerParams no_features = p;
  no_features.max_cnt = 0;
  EXPECT_THROW(FeatureTracker{no_features}, std::invalid_argument);
  TrackerParams fisheye_without_mask = p;
  fisheye_without_mask.fisheye = true;
  EXPECT_THROW(FeatureTracker{fisheye_without_mask}, std::invalid_argument);
  TrackerParams bad_threshold = p;
  bad_threshold.f_threshold = 0.0;
  EXPECT_THROW(FeatureTracker{bad_threshold}, std::invalid_argument);
  EXPECT_NO_THROW(FeatureTracker{p});
}

}  // namespace
}  // namespace feature_tracker
