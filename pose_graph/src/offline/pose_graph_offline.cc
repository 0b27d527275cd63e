// pose_graph_offline: feature tracker + estimator + loop closure and the 4-DOF pose graph on a
// bag in one process, without roscore, deterministically (see OfflinePoseGraph).
//   rosrun pose_graph pose_graph_offline <config.yaml> <bag> [--output-dir D] [--vins-folder F]
//                                        [--progress S]
// Writes vins_result_no_loop.csv (every frame, VIO) and vins_result_loop.csv (every keyframe of
// the graph, loop-corrected) into D (default: the config's output_path).
#include <camera_model/config_file.h>
#include <opencv2/core.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "offline/bag_runner.h"
#include "pose_graph/place_recognition/binary_vocabulary.h"
#include "pose_graph/pose_graph_params.h"
#include "pose_graph/src/offline/offline_pose_graph.h"

namespace {

void printUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: pose_graph_offline <config.yaml> <bag> [--output-dir D] [--vins-folder F]\n"
               "                          [--progress S]\n"
               "  --output-dir D   write vins_result_no_loop.csv and vins_result_loop.csv there "
               "instead of the config's output_path\n"
               "  --vins-folder F  folder holding config/fisheye_mask.jpg and support_files/ "
               "(the vocabulary; default: two folders above the config's)\n"
               "  --progress S     a progress line every S seconds of bag (0: none; default 10)\n");
}

// As vins_offline: the repository root when the config is config/<name>/<file>.yaml.
std::string defaultVinsFolder(const std::string& config_file) {
  return std::filesystem::absolute(config_file).parent_path().parent_path().parent_path().string();
}

}  // namespace

int main(int argc, char** argv) {
  // One OpenCV thread, as vins_offline: cheaper for small calls, and nothing left to chance.
  cv::setNumThreads(1);
  vins_estimator::offline::BagRunOptions options;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "pose_graph_offline: %s needs a value\n", name);
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--output-dir") {
      options.output_dir = value("--output-dir");
    } else if (arg == "--vins-folder") {
      options.vins_folder = value("--vins-folder");
    } else if (arg == "--progress") {
      const std::string text = value("--progress");
      char* end = nullptr;
      options.progress_interval = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0') {
        std::fprintf(stderr, "pose_graph_offline: --progress needs a number of seconds, got '%s'\n",
                     text.c_str());
        return 2;
      }
    } else if (arg == "-h" || arg == "--help") {
      printUsage(stdout);
      return 0;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "pose_graph_offline: unknown option '%s'\n", arg.c_str());
      printUsage(stderr);
      return 2;
    } else {
      positional.push_back(arg);
    }
  }
  if (positional.size() != 2) {
    printUsage(stderr);
    return 2;
  }
  options.config_file = positional[0];
  options.bag_path = positional[1];
  if (options.vins_folder.empty()) options.vins_folder = defaultVinsFolder(options.config_file);

  try {
    pose_graph::PoseGraphParams params = pose_graph::loadPoseGraphParams(options.config_file);
    // The launch file's node parameters: every keyframe, no display shift.
    pose_graph::applyNodeParams(options.vins_folder, 0, 0.0, 0.0, 0.0, &params);
    // Both CSVs in one folder: --output-dir (the runner creates it) or output_path.
    std::string output_dir = options.output_dir.empty() ? params.output_path : options.output_dir;
    if (output_dir.back() != '/') output_dir += '/';
    params.result_csv = output_dir + "vins_result_loop.csv";
    pose_graph::offline::OfflinePoseGraph pose_graph(params);
    options.on_keyframe = [&pose_graph](const vins_estimator::offline::KeyframeWithImage& kf) {
      pose_graph.addKeyframe(kf);
    };
    vins_estimator::offline::BagRunner runner(options);
    std::fprintf(stderr, "[pose_graph_offline] %s -> %s, %s (loop closure %s)\n",
                 options.bag_path.c_str(), runner.estimatorParams().result_csv.c_str(),
                 params.result_csv.c_str(), params.loop_closure ? "on" : "off");
    const vins_estimator::offline::RunSummary summary = runner.run();
    pose_graph.writeResult();
    vins_estimator::offline::printSummary(summary, stdout);
    pose_graph::offline::printLoopSummary(pose_graph.stats(), stdout);
  } catch (const camera_model::ConfigError& e) {
    std::fprintf(stderr, "pose_graph_offline: bad configuration: %s\n", e.what());
    return 2;
  } catch (const pose_graph::VocabularyError& e) {
    std::fprintf(stderr, "pose_graph_offline: cannot load the vocabulary: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pose_graph_offline: %s\n", e.what());
    return 1;
  }
  return 0;
}
