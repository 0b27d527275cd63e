// Runs LoopDetector over keyframes with true poses and exact 3-D window points (made by
// support_files/scripts/make_loop_frames.py from a simulated bag) and scores every verified loop
// against the truth: T_old_cur translation error and relative yaw error. A loop is wrong when
// off by more than 0.3 m or 3 deg. The VIO world is the true world (no drift).
//   pose_graph_evaluate_loop_detection <frames folder> [camera config] [recent_keyframes_excluded]
#include "pose_graph/place_recognition/loop_detector.h"
#include "pose_graph/place_recognition/loop_verification.h"

#include <camera_model/camera.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct TruePose {
  Eigen::Matrix3d R_wb;
  Eigen::Vector3d t_wb;
};

pose_graph::KeyframeInput readKeyframe(const std::string& stem, TruePose& pose) {
  std::ifstream file(stem + ".txt");
  if (!file) throw std::runtime_error(stem + ".txt: cannot open");
  int count = 0;
  for (int k = 0; k < 9; ++k) file >> pose.R_wb(k / 3, k % 3);
  file >> pose.t_wb.x() >> pose.t_wb.y() >> pose.t_wb.z() >> count;
  pose_graph::KeyframeInput input;
  input.image = cv::imread(stem + ".png", cv::IMREAD_GRAYSCALE);
  if (!file || input.image.empty()) throw std::runtime_error(stem + ": bad keyframe files");
  input.timestamp = std::stod(std::filesystem::path(stem).filename().string()) * 1e-9;
  input.p_vio = pose.t_wb;
  input.q_vio = Eigen::Quaterniond(pose.R_wb);
  for (int k = 0; k < count; ++k) {
    pose_graph::KeyframePointObservation point;
    point.feature_id = k;
    file >> point.pixel.x() >> point.pixel.y() >> point.world.x() >> point.world.y() >> point.world.z();
    input.points.push_back(point);
  }
  if (!file) throw std::runtime_error(stem + ".txt: truncated");
  return input;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <frames folder> [camera config] [recent_keyframes_excluded]\n",
                 argv[0]);
    return 2;
  }
  cv::setNumThreads(1);
  try {
    const std::string folder = argv[1];
    const std::string config =
        argc > 2 ? argv[2] : std::string(VINS_REPO_DIR) + "/config/euroc/euroc_config.yaml";
    pose_graph::LoopDetectorParams params;
    if (argc > 3) params.recent_keyframes_excluded = std::stoi(argv[3]);
    Eigen::Matrix3d R_bc;
    Eigen::Vector3d t_bc;
    std::ifstream extrinsic(folder + "/extrinsic.txt");
    for (int k = 0; k < 9; ++k) extrinsic >> R_bc(k / 3, k % 3);
    extrinsic >> t_bc.x() >> t_bc.y() >> t_bc.z();
    if (!extrinsic) throw std::runtime_error(folder + "/extrinsic.txt: missing or bad");
    auto vocabulary = std::make_shared<pose_graph::BinaryVocabulary>(pose_graph::BinaryVocabulary::load(
        std::string(VINS_REPO_DIR) + "/support_files/brief_k10L4.bin"));
    pose_graph::LoopDetector detector(vocabulary, camera_model::loadCameraFromYaml(config), R_bc,
                                      t_bc, params);

    std::vector<std::string> stems;
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
      if (entry.path().extension() == ".png") stems.push_back((entry.path().parent_path() / entry.path().stem()).string());
    }
    std::sort(stems.begin(), stems.end());
    std::vector<TruePose> truth(stems.size());
    int candidates = 0, loops = 0, wrong = 0;
    std::vector<double> translation_errors, yaw_errors, verify_ms;
    for (size_t i = 0; i < stems.size(); ++i) {
      const pose_graph::KeyframeInput input = readKeyframe(stems[i], truth[i]);
      const pose_graph::LoopDetection d = detector.addKeyframe(static_cast<int>(i), input);
      if (d.candidate_index < 0) continue;
      ++candidates;
      verify_ms.push_back(d.timings.verify_ms);
      if (!d.loop) continue;
      const TruePose& old = truth[d.loop->old_index];
      const Eigen::Vector3d t_true = old.R_wb.transpose() * (truth[i].t_wb - old.t_wb);
      const double yaw_true =
          pose_graph::wrapAngle(pose_graph::yawOf(truth[i].R_wb) - pose_graph::yawOf(old.R_wb));
      const double t_error = (d.loop->relative_t - t_true).norm();
      const double yaw_error =
          std::abs(pose_graph::wrapAngle(d.loop->relative_yaw - yaw_true)) * 180.0 / M_PI;
      const bool is_wrong = t_error > 0.3 || yaw_error > 3.0;
      ++loops;
      wrong += is_wrong;
      if (!is_wrong) {
        translation_errors.push_back(t_error);
        yaw_errors.push_back(yaw_error);
      }
      std::printf("keyframe %3zu -> %3d: %3d inliers, true |t| %.2f m, error %.3f m %.2f deg%s\n", i,
                  d.loop->old_index, d.loop->inliers, t_true.norm(), t_error, yaw_error,
                  is_wrong ? "  WRONG" : "");
    }
    std::printf("  figure: keyframes = %zu\n", stems.size());
    std::printf("  figure: candidates = %d\n", candidates);
    std::printf("  figure: verified loops = %d\n", loops);
    std::printf("  figure: wrong loops (> 0.3 m or > 3 deg) = %d\n", wrong);
    std::printf("  figure: median translation error of right loops = %.3f m\n", median(translation_errors));
    std::printf("  figure: median yaw error of right loops = %.2f deg\n", median(yaw_errors));
    std::printf("  figure: median verify = %.2f ms/candidate\n", median(verify_ms));
  } catch (const std::exception& error) {
    std::fprintf(stderr, "[evaluate_loop_detection] %s\n", error.what());
    return 1;
  }
  return 0;
}
