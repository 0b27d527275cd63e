// LoopDetector on a synthetic revisit: old keyframes are real EuRoC images with 3-D points of
// known geometry; many keyframes later the same place is seen again (the image shifted by a few
// pixels, brighter) in a drifted VIO world. The recovered T_old_cur must match the truth, and
// unrelated images or wrong geometry must give no loop.
#include "pose_graph/place_recognition/loop_detector.h"
#include "pose_graph/place_recognition/loop_verification.h"

#include "place_test_data.h"

#include <camera_model/camera.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

namespace pose_graph {
namespace {

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.t + t}; }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return R * p + t; }
  Pose inverse() const { return {R.transpose(), -R.transpose() * t}; }
};

Pose makePose(double yaw_deg, double pitch_deg, double roll_deg, const Eigen::Vector3d& t) {
  const double d = M_PI / 180.0;
  Pose pose;
  pose.R = (Eigen::AngleAxisd(yaw_deg * d, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch_deg * d, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll_deg * d, Eigen::Vector3d::UnitX())).toRotationMatrix();
  pose.t = t;
  return pose;
}

// EuRoC's cam0 in the body frame (rounded).
Pose cameraInBody() {
  Pose T_bc;
  T_bc.R << 0.0149, -0.9999, 0.0041, 0.9996, 0.0150, 0.0257, -0.0258, 0.0038, 0.9997;
  T_bc.R = Eigen::Quaterniond(T_bc.R).normalized().toRotationMatrix();
  T_bc.t = Eigen::Vector3d(-0.0216, -0.0647, 0.0098);
  return T_bc;
}

cv::Mat shiftedBrighter(const cv::Mat& image, const cv::Point2f& shift) {
  cv::Mat out;
  const cv::Mat affine = (cv::Mat_<double>(2, 3) << 1, 0, shift.x, 0, 1, shift.y);
  cv::warpAffine(image, out, affine, image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  out.convertTo(out, CV_8U, 0.9, 12.0);
  return out;
}

TEST(LoopCandidate, BestAboveMinimumNeedsASupportingResultAndTheOldestIsChosen) {
  // Best first, as the database returns them.
  EXPECT_EQ(selectLoopCandidate({{7, 0.20}, {3, 0.03}, {9, 0.02}, {1, 0.01}}, 0.05, 0.015), 1);
  EXPECT_EQ(selectLoopCandidate({{7, 0.20}, {8, 0.03}}, 0.05, 0.015), 0);
  EXPECT_EQ(selectLoopCandidate({{7, 0.20}, {3, 0.01}, {1, 0.005}}, 0.05, 0.015), -1);  // alone
  EXPECT_EQ(selectLoopCandidate({{7, 0.20}}, 0.05, 0.015), -1);
  EXPECT_EQ(selectLoopCandidate({{7, 0.05}, {3, 0.04}}, 0.05, 0.015), -1);  // best not above 0.05
  EXPECT_EQ(selectLoopCandidate({}, 0.05, 0.015), -1);
}

class LoopDetectorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string vocabulary_path = std::string(VINS_REPO_DIR) + "/support_files/brief_k10L4.bin";
    if (!std::filesystem::exists(vocabulary_path)) GTEST_SKIP() << "no " << vocabulary_path;
    euroc = testing::loadEurocImages();
    for (const cv::Mat& image : testing::loadUnrelatedImages()) {
      cv::Mat resized;
      cv::resize(image, resized, cv::Size(752, 480));
      unrelated.push_back(resized);
    }
    if (euroc.size() < 20 || unrelated.size() < 10) GTEST_SKIP() << "no EuRoC / skimage images";
    vocabulary = std::make_shared<BinaryVocabulary>(BinaryVocabulary::load(vocabulary_path));
    camera = camera_model::loadCameraFromYaml(std::string(VINS_REPO_DIR) +
                                              "/config/euroc/euroc_config.yaml");
    params.recent_keyframes_excluded = 5;  // the defaults (50) are tested separately
  }

  LoopDetector makeDetector(const LoopDetectorParams& p) const {
    return LoopDetector(vocabulary, camera, T_bc.R, T_bc.t, p);
  }

  // Window points at corners of `image`; their 3-D points come from the pixel shifted back by
  // `shift` seen by the camera of body pose T_w_b_true at random depths, expressed in the VIO
  // world T_vio_true (the drift).
  KeyframeInput placeKeyframe(const cv::Mat& image, const cv::Point2f& shift, const Pose& T_w_b_true,
                              const Pose& T_vio_true, const Pose& T_w_b_vio, std::mt19937& rng) const {
    KeyframeInput input;
    input.image = image;
    input.p_vio = T_w_b_vio.t;
    input.q_vio = Eigen::Quaterniond(T_w_b_vio.R);
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(image, corners, 150, 0.01, 30);
    std::uniform_real_distribution<double> depth(2.0, 8.0);
    const Pose T_w_c = T_w_b_true * T_bc;
    for (size_t i = 0; i < corners.size(); ++i) {
      const cv::Point2f seen_from_place = corners[i] - shift;
      Eigen::Vector3d ray;
      camera->liftProjective(Eigen::Vector2d(seen_from_place.x, seen_from_place.y), ray);
      KeyframePointObservation point;
      point.feature_id = 1000 + static_cast<int>(i);
      point.world = T_vio_true * (T_w_c * (ray / ray.z() * depth(rng)));
      point.pixel = Eigen::Vector2d(corners[i].x, corners[i].y);
      camera->liftProjective(point.pixel, ray);
      point.normalized = ray.head<2>() / ray.z();
      input.points.push_back(point);
    }
    return input;
  }

  // Keyframes 0-2: EuRoC frames 10, 12, 14 (the MAV hardly moves: one true pose), 3-10: unrelated
  // images far away.
  void addMap(LoopDetector& detector, std::mt19937& rng) const {
    for (int i = 0; i < 3; ++i) {
      const auto input = placeKeyframe(euroc[10 + 2 * i], {0, 0}, T_place, Pose(), T_place, rng);
      EXPECT_FALSE(detector.addKeyframe(i, input).loop);
    }
    for (int i = 3; i <= 10; ++i) {
      const Pose far = makePose(20.0 * i, 0, 0, Eigen::Vector3d(5.0 * i, 2.0, 1.0));
      const auto input = placeKeyframe(unrelated[i - 3], {0, 0}, far, Pose(), far, rng);
      EXPECT_FALSE(detector.addKeyframe(i, input).loop) << "keyframe " << i;
    }
  }

  KeyframeInput revisit(const Pose& T_rel_true, std::mt19937& rng) const {
    const Pose T_w_cur_vio = T_drift * T_place * T_rel_true;
    return placeKeyframe(shiftedBrighter(euroc[10], shift), shift, T_place, T_drift, T_w_cur_vio, rng);
  }

  std::vector<cv::Mat> euroc, unrelated;
  std::shared_ptr<BinaryVocabulary> vocabulary;
  camera_model::CameraPtr camera;
  LoopDetectorParams params;
  const Pose T_bc = cameraInBody();
  const Pose T_place = makePose(80, 2, -3, Eigen::Vector3d(0.9, 2.2, 1.0));
  const Pose T_drift = makePose(12, 0, 0, Eigen::Vector3d(1.5, -0.7, 0.3));  // VIO world drift
  const cv::Point2f shift{4.0f, 3.0f};
};

TEST_F(LoopDetectorTest, RevisitGivesTheTrueRelativePose) {
  LoopDetector detector = makeDetector(params);
  std::mt19937 rng(7);
  addMap(detector, rng);
  const Pose T_rel_true = makePose(6, 1, -1, Eigen::Vector3d(0.35, -0.2, 0.05));
  const KeyframeInput input = revisit(T_rel_true, rng);
  const LoopDetection detection = detector.addKeyframe(11, input);
  ASSERT_TRUE(detection.loop) << detection.rejection << " candidate " << detection.candidate_index
                              << " score " << detection.candidate_score << " matches "
                              << detection.descriptor_matches << " F " << detection.fundamental_inliers
                              << " PnP " << detection.pnp_inliers;
  const LoopConstraint& loop = *detection.loop;
  EXPECT_EQ(loop.current_index, 11);
  EXPECT_LE(loop.old_index, 2);
  // Window points are Shi-Tomasi corners (as the tracker's), the old keyframe's are FAST corners:
  // nearly all find a descriptor match, about half of them on the same pixel.
  EXPECT_GE(detection.descriptor_matches, 0.8 * input.points.size());
  EXPECT_GE(loop.inliers, 30) << "matches " << detection.descriptor_matches << " F "
                              << detection.fundamental_inliers << " of " << input.points.size();
  EXPECT_EQ(loop.old_normalized.size(), static_cast<size_t>(loop.inliers));
  ASSERT_EQ(loop.current_feature_ids.size(), static_cast<size_t>(loop.inliers));
  for (int id : loop.current_feature_ids) {
    EXPECT_TRUE(id >= 1000 && id < 1000 + static_cast<int>(input.points.size()));
  }

  const double translation_error = (loop.relative_t - T_rel_true.t).norm();
  const double rotation_error_deg =
      Eigen::AngleAxisd(loop.relative_q.toRotationMatrix().transpose() * T_rel_true.R).angle() * 180 / M_PI;
  const Pose T_w_old_vio = T_drift * T_place;
  const Pose T_w_cur_vio = T_w_old_vio * T_rel_true;
  const double true_yaw = wrapAngle(yawOf(T_w_cur_vio.R) - yawOf(T_w_old_vio.R));
  std::printf("loop %d -> %d: %d inliers, translation error %.4f m, rotation error %.3f deg\n",
              loop.current_index, loop.old_index, loop.inliers, translation_error, rotation_error_deg);
  EXPECT_LT(translation_error, 0.05) << loop.relative_t.transpose();
  EXPECT_LT(rotation_error_deg, 0.5);
  EXPECT_LT(std::abs(loop.relative_yaw - true_yaw) * 180 / M_PI, 0.5);
  EXPECT_GT(detection.timings.describe_ms, 0.0);
  EXPECT_GT(detection.timings.verify_ms, 0.0);
}

TEST_F(LoopDetectorTest, UnrelatedImagesAndWrongGeometryGiveNoLoop) {
  LoopDetector detector = makeDetector(params);
  std::mt19937 rng(8);
  addMap(detector, rng);
  // A picture never seen before.
  const Pose nowhere = makePose(-40, 0, 0, Eigen::Vector3d(1, 1, 1));
  const LoopDetection unseen =
      detector.addKeyframe(11, placeKeyframe(unrelated[9], {0, 0}, nowhere, Pose(), nowhere, rng));
  EXPECT_FALSE(unseen.loop);
  // The right place in appearance, but 3-D points that do not fit it: PnP must reject it.
  KeyframeInput scrambled = revisit(Pose(), rng);
  std::shuffle(scrambled.points.begin() + 1, scrambled.points.end(), rng);
  for (size_t i = 0; i < scrambled.points.size(); ++i) {
    scrambled.points[i].pixel = revisit(Pose(), rng).points[i].pixel;
  }
  KeyframeInput wrong_points = revisit(Pose(), rng);
  for (size_t i = 0; i < wrong_points.points.size(); ++i) {
    wrong_points.points[i].world = scrambled.points[i].world;
  }
  const LoopDetection wrong = detector.addKeyframe(12, wrong_points);
  EXPECT_FALSE(wrong.loop);
  EXPECT_LE(wrong.candidate_index, 2);  // the appearance did find the place
  EXPECT_GE(wrong.fundamental_inliers, 25);
  EXPECT_EQ(wrong.rejection, "too few PnP inliers");
}

TEST_F(LoopDetectorTest, LargeRelativeYawIsRejected) {
  LoopDetector detector = makeDetector(params);
  std::mt19937 rng(9);
  addMap(detector, rng);
  const LoopDetection detection =
      detector.addKeyframe(11, revisit(makePose(40, 0, 0, Eigen::Vector3d(0.2, 0, 0)), rng));
  EXPECT_FALSE(detection.loop);
  EXPECT_EQ(detection.rejection, "relative yaw too large");
}

TEST_F(LoopDetectorTest, DefaultParamsSkipTheNewestFiftyKeyframes) {
  LoopDetector detector = makeDetector(LoopDetectorParams());
  std::mt19937 rng(10);
  addMap(detector, rng);
  const LoopDetection detection = detector.addKeyframe(11, revisit(Pose(), rng));
  EXPECT_FALSE(detection.loop);
  EXPECT_EQ(detection.rejection, "no candidate");
  EXPECT_THROW(detector.addKeyframe(11, revisit(Pose(), rng)), std::invalid_argument);
  KeyframeInput no_image;
  EXPECT_THROW(detector.addKeyframe(20, no_image), std::invalid_argument);
}

TEST_F(LoopDetectorTest, SavedKeyframesLoadIdenticallyAndStillCloseTheLoop) {
  LoopDetector detector = makeDetector(params);
  std::mt19937 rng(11);
  addMap(detector, rng);
  const PlaceKeyframe* stored = detector.keyframe(1);
  ASSERT_NE(stored, nullptr);
  EXPECT_TRUE(stored->image.empty());  // save_image is off
  EXPECT_GT(stored->keypoints.size(), 300u);
  EXPECT_LE(stored->keypoints.size(), 500u);

  const std::string path = "place_keyframes.bin";
  const std::string bytes = detector.placeData();
  LoopDetector loaded = makeDetector(params);
  loaded.replacePlaceData(bytes, path);
  ASSERT_EQ(loaded.size(), detector.size());
  for (int i = 0; i < detector.size(); ++i) {
    const PlaceKeyframe* a = detector.keyframe(i);
    const PlaceKeyframe* b = loaded.keyframe(i);
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(a->timestamp, b->timestamp);
    ASSERT_EQ(a->descriptors.size(), b->descriptors.size());
    EXPECT_TRUE(a->descriptors == b->descriptors);
    EXPECT_TRUE(a->keypoints == b->keypoints);
    EXPECT_TRUE(a->keypoints_normalized == b->keypoints_normalized);
    ASSERT_EQ(a->bow.size(), b->bow.size());
    for (size_t k = 0; k < a->bow.size(); ++k) EXPECT_EQ(a->bow[k].weight, b->bow[k].weight);
  }
  EXPECT_TRUE(loaded.addKeyframe(11, revisit(Pose(), rng)).loop);
  // Replacing drops the keyframe added since; keepKeyframesBefore forgets the newest.
  loaded.replacePlaceData(bytes, path);
  EXPECT_EQ(loaded.size(), detector.size());
  loaded.keepKeyframesBefore(5);
  std::cout << "  figure: keyframes kept before index 5: " << loaded.size() << std::endl;
  EXPECT_EQ(loaded.size(), 5);
  EXPECT_EQ(loaded.keyframe(5), nullptr);

  std::string corrupt = bytes;
  corrupt[200] ^= 0x5a;
  try {
    loaded.replacePlaceData(corrupt, path);
    ADD_FAILURE() << "a corrupt store loaded";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
  }
  EXPECT_EQ(loaded.size(), 5);  // unchanged by the failed load
  EXPECT_THROW(loaded.replacePlaceData(bytes.substr(0, bytes.size() / 2), path),
               std::runtime_error);
  EXPECT_EQ(loaded.size(), 5);
}

}  // namespace
}  // namespace pose_graph
