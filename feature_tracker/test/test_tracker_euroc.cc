// FeatureTracker on the 95 real EuRoC V1_01 images with the real cam0 calibration:
// enough, well-spread, consistently identified features, correctly undistorted.
#include "feature_tracker/feature_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "euroc_images.h"

namespace feature_tracker {
namespace {

const std::string kEurocConfig = std::string(VINS_REPO_DIR) + "/config/euroc/euroc_config.yaml";

class EurocTracking : public ::testing::Test {
 protected:
  void SetUp() override {
    images_ = testing::listEurocImages();
    if (images_.size() < 95) {
      GTEST_SKIP() << "EuRoC images missing under " << testing::eurocCam0Dir();
    }
  }
  std::vector<testing::EurocImage> images_;
};

TEST_F(EurocTracking, EveryFramePublishedWithConsistentFeatures) {
  TrackerParams params = loadTrackerParams(kEurocConfig);
  params.freq = 0.0;  // every frame
  params.max_cnt = 150;
  FeatureTracker tracker(params);

  int published = 0;
  long total_features = 0, total_tracked = 0;
  std::map<int, int> final_track_length;   // id -> longest track length seen
  std::map<int, int> last_seen_frame;      // id -> frame index
  std::map<int, Feature> previous_frame;   // features of the previous published frame
  double previous_time = 0.0;
  int max_id_so_far = -1;
  double worst_reprojection = 0.0, worst_velocity = 0.0;
  for (size_t k = 0; k < images_.size(); ++k) {
    const cv::Mat image = cv::imread(images_[k].path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty()) << images_[k].path;
    const FrameResult r = tracker.processImage(image, images_[k].timestamp);
    if (k == 0) {
      // The first frame is published at once: every feature new, no velocity yet.
      EXPECT_EQ(r.status, FrameStatus::kFirstFrame);
      EXPECT_TRUE(isPublished(r.status));
      EXPECT_GT(tracker.trackedCount(), 100u);
      EXPECT_EQ(r.features.size(), tracker.trackedCount());
      for (const Feature& f : r.features) {
        EXPECT_EQ(f.track_length, 1);
        EXPECT_EQ(f.velocity, Eigen::Vector2d::Zero());
        EXPECT_EQ(f.previous_pixel, f.pixel);
        previous_frame[f.id] = f;
        max_id_so_far = std::max(max_id_so_far, f.id);
      }
      previous_time = images_[k].timestamp;
      continue;
    }
    ASSERT_EQ(r.status, FrameStatus::kPublished) << frameStatusName(r.status);
    EXPECT_FALSE(r.restarted);
    ++published;
    std::set<int> ids;
    int newest_max = max_id_so_far;
    std::map<int, Feature> this_frame;
    for (const Feature& f : r.features) {
      EXPECT_TRUE(ids.insert(f.id).second) << "duplicate id " << f.id << " in frame " << k;
      EXPECT_GE(f.pixel.x, 0.0f);
      EXPECT_GE(f.pixel.y, 0.0f);
      EXPECT_LT(f.pixel.x, 752.0f);
      EXPECT_LT(f.pixel.y, 480.0f);
      EXPECT_DOUBLE_EQ(f.normalized.z(), 1.0);
      // Ids: a feature not seen in the previous frame must be new and get a fresh, larger id;
      // a vanished id never comes back.
      if (f.track_length == 1) {
        EXPECT_GT(f.id, max_id_so_far) << "new feature reuses an old id";
        EXPECT_EQ(f.velocity.norm(), 0.0);
      } else {
        ASSERT_TRUE(previous_frame.count(f.id)) << "id " << f.id << " reappeared";
        if (previous_frame.count(f.id)) {
          EXPECT_EQ(f.track_length, previous_frame[f.id].track_length + 1);
          const Eigen::Vector2d expected_velocity =
              (f.normalized - previous_frame[f.id].normalized).head<2>() /
              (images_[k].timestamp - previous_time);
          worst_velocity = std::max(worst_velocity, (f.velocity - expected_velocity).norm());
        }
      }
      newest_max = std::max(newest_max, f.id);
      // The normalized point projects back onto the tracked pixel.
      Eigen::Vector2d reprojected;
      params.camera->spaceToPlane(f.normalized, reprojected);
      worst_reprojection = std::max(
          worst_reprojection, (reprojected - Eigen::Vector2d(f.pixel.x, f.pixel.y)).norm());
      total_tracked += f.track_length >= 2 ? 1 : 0;
      final_track_length[f.id] = std::max(final_track_length[f.id], f.track_length);
      last_seen_frame[f.id] = static_cast<int>(k);
      this_frame[f.id] = f;
    }
    max_id_so_far = newest_max;
    total_features += static_cast<long>(r.features.size());
    EXPECT_LE(r.features.size(), 150u);
    previous_frame = std::move(this_frame);
    previous_time = images_[k].timestamp;
  }
  std::vector<int> lengths;
  for (const auto& kv : final_track_length) lengths.push_back(kv.second);
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  const int median_length = lengths[lengths.size() / 2];
  const double mean_features = static_cast<double>(total_features) / published;
  const double mean_tracked = static_cast<double>(total_tracked) / published;

  std::printf("  figure: published frames = %d (threshold 94)\n", published);
  std::printf("  figure: mean features per published frame = %.1f (threshold 120)\n",
              mean_features);
  std::printf("  figure: mean tracked (length >= 2) features per published frame = %.1f "
              "(threshold 120)\n", mean_tracked);
  std::printf("  figure: median track length = %d frames over %zu ids (threshold 5)\n",
              median_length, lengths.size());
  std::printf("  figure: worst normalized-point reprojection error = %.2e px (threshold 1e-3)\n",
              worst_reprojection);
  std::printf("  figure: worst velocity inconsistency = %.2e 1/s (threshold 1e-9)\n",
              worst_velocity);
  EXPECT_EQ(published, 94);
  EXPECT_GE(mean_features, 120.0);
  EXPECT_GE(mean_tracked, 120.0);
  EXPECT_GE(median_length, 5);
  EXPECT_LT(worst_reprojection, 1e-3);
  EXPECT_LT(worst_velocity, 1e-9);
}

TEST_F(EurocTracking, TenHertzOnTheTwentyHertzCamera) {
  const TrackerParams params = loadTrackerParams(kEurocConfig);  // freq: 10
  FeatureTracker tracker(params);
  int published = 0;
  std::map<int, Eigen::Vector3d> previous;  // id -> normalized point at the previous publication
  double previous_time = 0.0, worst_velocity = 0.0;
  for (const auto& img : images_) {
    const FrameResult r = tracker.processImage(cv::imread(img.path, cv::IMREAD_GRAYSCALE),
                                               img.timestamp);
    ASSERT_FALSE(isRejected(r.status)) << r.message;
    if (r.status != FrameStatus::kPublished) continue;
    ++published;
    std::map<int, Eigen::Vector3d> now;
    for (const Feature& f : r.features) {
      now[f.id] = f.normalized;
      if (!previous.count(f.id)) continue;
      // Velocity spans the two published frames (0.1 s), not the skipped frame between.
      const Eigen::Vector2d expected =
          (f.normalized - previous[f.id]).head<2>() / (img.timestamp - previous_time);
      worst_velocity = std::max(worst_velocity, (f.velocity - expected).norm());
    }
    previous = std::move(now);
    previous_time = img.timestamp;
  }
  const double duration = images_.back().timestamp - images_.front().timestamp;
  const double rate = published / duration;
  std::printf("  figure: published rate at freq 10 = %.2f Hz (threshold 10 +- 0.5)\n", rate);
  std::printf("  figure: worst velocity inconsistency at freq 10 = %.2e 1/s (threshold 1e-9)\n",
              worst_velocity);
  EXPECT_NEAR(rate, 10.0, 0.5);
  EXPECT_LT(worst_velocity, 1e-9);
}

// Real textures, real sensor noise plus 2 grey levels, under a known image motion: each real
// image warped by a random walk of similarities (up to 10 px and 0.6 deg per image, 0.5% scale),
// tracked every image. Truth: a feature's detection pixel carried by the known warps.
TEST_F(EurocTracking, TracksRealTexturesUnderKnownMotion) {
  TrackerParams params = loadTrackerParams(kEurocConfig);
  params.freq = 0.0;
  constexpr int kSequences = 10, kFramesPerSequence = 20;
  std::vector<double> errors;
  int wrong = 0;
  for (int s = 0; s < kSequences; ++s) {
    const cv::Mat base =
        cv::imread(images_[static_cast<size_t>(s) * 9].path, cv::IMREAD_GRAYSCALE);
    FeatureTracker tracker(params);
    cv::RNG rng(static_cast<uint64_t>(s) + 1);
    cv::Matx33d warp = cv::Matx33d::eye(), previous_warp = warp;
    std::map<int, std::pair<cv::Matx33d, cv::Point2f>> detections;  // id -> warp, pixel
    for (int k = 0; k < kFramesPerSequence; ++k) {
      if (k > 0) {
        const cv::Mat step = cv::getRotationMatrix2D(cv::Point2f(376, 240), rng.uniform(-0.6, 0.6),
                                                     1.0 + rng.uniform(-0.005, 0.005));
        cv::Matx33d step3 = cv::Matx33d::eye();
        for (int r = 0; r < 2; ++r) {
          for (int c = 0; c < 3; ++c) step3(r, c) = step.at<double>(r, c);
        }
        step3(0, 2) += rng.uniform(-10.0, 10.0);
        step3(1, 2) += rng.uniform(-10.0, 10.0);
        previous_warp = warp;
        warp = step3 * warp;
      }
      cv::Mat image, noisy;
      cv::warpPerspective(base, image, cv::Mat(warp), base.size(), cv::INTER_LINEAR,
                          cv::BORDER_REFLECT);
      cv::Mat noise(image.size(), CV_16S);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
      cv::add(image, noise, noisy, cv::noArray(), CV_8U);
      const FrameResult r = tracker.processImage(noisy, 100.0 + 0.05 * k);
      ASSERT_FALSE(isRejected(r.status)) << r.message;
      for (const Feature& f : r.features) {
        if (f.track_length == 1) {
          detections[f.id] = {warp, f.pixel};
          continue;
        }
        // Detected in the first image, which publishes nothing: seen first one image later.
        if (!detections.count(f.id)) detections[f.id] = {previous_warp, f.previous_pixel};
        const auto& [detection_warp, detection_pixel] = detections.at(f.id);
        const cv::Matx33d carry = warp * detection_warp.inv();
        const cv::Vec3d p = carry * cv::Vec3d(detection_pixel.x, detection_pixel.y, 1.0);
        // Near the mirrored border the content is not the warped scene: no truth there.
        const cv::Point2d truth(p[0] / p[2], p[1] / p[2]);
        const cv::Vec3d origin = warp.inv() * cv::Vec3d(truth.x, truth.y, 1.0);
        if (origin[0] < 25 || origin[0] > 727 || origin[1] < 25 || origin[1] > 455) continue;
        const double error = std::hypot(f.pixel.x - truth.x, f.pixel.y - truth.y);
        if (error > 2.0) ++wrong;
        errors.push_back(error);
      }
    }
  }
  ASSERT_GT(errors.size(), 10000u);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p90 = errors[errors.size() * 9 / 10];
  const double wrong_fraction = static_cast<double>(wrong) / errors.size();
  std::printf("  figure: warped real images: median tracking error %.3f px, 90th percentile %.3f px "
              "(thresholds 0.3, 0.8) over %zu observations; off by > 2 px %.4f (threshold 0.02)\n",
              median, p90, errors.size(), wrong_fraction);
  EXPECT_LT(median, 0.3);
  EXPECT_LT(p90, 0.8);
  EXPECT_LT(wrong_fraction, 0.02);
}

TEST_F(EurocTracking, FisheyeMaskKeepsFeaturesInside) {
  TrackerParams params = loadTrackerParams(kEurocConfig);
  params.freq = 0.0;
  params.fisheye = true;
  params.fisheye_mask = cv::Mat::zeros(480, 752, CV_8UC1);
  cv::circle(params.fisheye_mask, cv::Point(376, 240), 200, cv::Scalar(255), cv::FILLED);
  FeatureTracker tracker(params);
  int outside = 0, total = 0;
  for (size_t k = 0; k < 20; ++k) {
    const FrameResult r = tracker.processImage(
        cv::imread(images_[k].path, cv::IMREAD_GRAYSCALE), images_[k].timestamp);
    for (const Feature& f : r.features) {
      ++total;
      outside += params.fisheye_mask.at<uchar>(cv::Point(f.pixel)) == 0 ? 1 : 0;
    }
  }
  std::printf("  figure: features outside the fisheye mask = %d of %d (threshold 0)\n", outside,
              total);
  EXPECT_EQ(outside, 0);
  EXPECT_GT(total, 19 * 40);
}

TEST_F(EurocTracking, ExtremeButValidParameters) {
  struct Case {
    int max_cnt, min_dist;
  };
  for (const Case c : {Case{1, 30}, Case{2000, 0}, Case{150, 0}, Case{150, 200}}) {
    TrackerParams params = loadTrackerParams(kEurocConfig);
    params.freq = 0.0;
    params.max_cnt = c.max_cnt;
    params.min_dist = c.min_dist;
    FeatureTracker tracker(params);
    size_t most = 0;
    for (size_t k = 0; k < 5; ++k) {
      const FrameResult r = tracker.processImage(
          cv::imread(images_[k].path, cv::IMREAD_GRAYSCALE), images_[k].timestamp);
      ASSERT_FALSE(isRejected(r.status));
      EXPECT_LE(r.features.size(), static_cast<size_t>(c.max_cnt));
      std::set<std::pair<int, int>> pixels;
      for (const Feature& f : r.features) {
        EXPECT_TRUE(pixels.insert({cvRound(f.pixel.x), cvRound(f.pixel.y)}).second)
            << "two features on one pixel";
      }
      most = std::max(most, r.features.size());
    }
    std::printf("  figure: max_cnt %d, min_dist %d: most features in a frame = %zu "
                "(threshold <= %d, > 0)\n", c.max_cnt, c.min_dist, most, c.max_cnt);
    EXPECT_GT(most, 0u);
  }
}

}  // namespace
}  // namespace feature_tracker
