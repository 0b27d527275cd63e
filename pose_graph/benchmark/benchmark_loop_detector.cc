// Cost of loop detection per keyframe: describe (FAST + BRIEF of window points and corners +
// bag of words), query (database query + insertion) and verify (matching + fundamental + PnP
// RANSAC, per candidate). Keyframes: the 95 real EuRoC V1_01 images, each with the tracker's
// kind of window points (150 Shi-Tomasi corners, min distance 30) at 4 m depth; the MAV hardly
// moves, so after the 50 excluded keyframes every query finds and verifies a candidate. Also the
// database query alone with 2000 keyframes (the paper's database size). Figures are CPU time of
// the one thread (OpenCV limited to it), so they do not depend on other jobs' load.
//   pose_graph_benchmark_loop_detector [repetitions]
#include "pose_graph/place_recognition/loop_detector.h"

#include <camera_model/camera.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

std::vector<cv::Mat> loadEurocImages() {
  std::vector<std::string> paths;
  const std::string dir = std::string(VINS_SHARED_DATA_DIR) + "/euroc_v101_micro/mav0/cam0/data";
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    if (entry.path().extension() == ".png") paths.push_back(entry.path().string());
  }
  std::sort(paths.begin(), paths.end());
  std::vector<cv::Mat> images;
  for (const std::string& path : paths) images.push_back(cv::imread(path, cv::IMREAD_GRAYSCALE));
  return images;
}

pose_graph::KeyframeInput makeKeyframe(const cv::Mat& image, const camera_model::Camera& camera,
                                       const Eigen::Matrix3d& R_bc) {
  pose_graph::KeyframeInput input;
  input.image = image;
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(image, corners, 150, 0.01, 30);
  for (size_t i = 0; i < corners.size(); ++i) {
    pose_graph::KeyframePointObservation point;
    point.feature_id = static_cast<int>(i);
    point.pixel = Eigen::Vector2d(corners[i].x, corners[i].y);
    Eigen::Vector3d ray;
    camera.liftProjective(point.pixel, ray);
    point.world = R_bc * (ray / ray.z() * 4.0);
    input.points.push_back(point);
  }
  return input;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // as the nodes run OpenCV; the detector reports thread CPU time
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const std::string repo = VINS_REPO_DIR;
  const auto vocabulary = std::make_shared<pose_graph::BinaryVocabulary>(
      pose_graph::BinaryVocabulary::load(repo + "/support_files/brief_k10L4.bin"));
  const auto camera = camera_model::loadCameraFromYaml(repo + "/config/euroc/euroc_config.yaml");
  const std::vector<cv::Mat> images = loadEurocImages();
  if (images.empty()) {
    std::fprintf(stderr, "no EuRoC images under %s\n", VINS_SHARED_DATA_DIR);
    return 1;
  }
  Eigen::Matrix3d R_bc;
  R_bc << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  std::vector<pose_graph::KeyframeInput> keyframes;
  for (const cv::Mat& image : images) keyframes.push_back(makeKeyframe(image, *camera, R_bc));

  double describe = 0, query = 0, verify = 0;
  int verified = 0, loops = 0, keyframe_count = 0;
  for (int r = 0; r < repetitions; ++r) {
    pose_graph::LoopDetector detector(vocabulary, camera, R_bc, Eigen::Vector3d::Zero());
    for (size_t i = 0; i < keyframes.size(); ++i) {
      const pose_graph::LoopDetection d = detector.addKeyframe(static_cast<int>(i), keyframes[i]);
      describe += d.timings.describe_ms;
      query += d.timings.query_ms;
      ++keyframe_count;
      if (d.candidate_index >= 0) {
        verify += d.timings.verify_ms;
        ++verified;
        loops += d.loop.has_value();
      }
    }
  }

  // Query cost with 2000 keyframes: the BoW vectors of the images, repeated.
  pose_graph::BowDatabase database(vocabulary->wordCount());
  const pose_graph::BriefExtractor brief;
  std::vector<pose_graph::BowVector> bows;
  pose_graph::LoopDetector describer(vocabulary, camera, R_bc, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < keyframes.size(); ++i) {
    describer.addKeyframe(static_cast<int>(i), keyframes[i], false);
    bows.push_back(describer.keyframe(static_cast<int>(i))->bow);
  }
  while (database.size() < 2000) database.add(bows[database.size() % bows.size()]);
  const std::clock_t start = std::clock();
  int queries = 0;
  for (int r = 0; r < repetitions; ++r) {
    for (const auto& bow : bows) {
      database.query(bow, 4, database.size() - 50);
      ++queries;
    }
  }
  const double query_2000 = 1e3 * static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC / queries;

  std::printf("loop detector: %d keyframes (%zu images x %d), %d candidates verified, %d loops\n",
              keyframe_count, keyframes.size(), repetitions, verified, loops);
  std::printf("  figure: describe = %.2f ms/keyframe\n", describe / keyframe_count);
  std::printf("  figure: query (up to 95 keyframes) = %.3f ms/keyframe\n", query / keyframe_count);
  std::printf("  figure: query (2000 keyframes) = %.3f ms/keyframe\n", query_2000);
  std::printf("  figure: verify = %.2f ms/candidate\n", verified ? verify / verified : 0.0);
  return 0;
}
