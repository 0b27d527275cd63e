// pose_graph_offline: feature tracker + estimator + loop closure and the 4-DOF pose graph on a
// bag in one process, without roscore, deterministically (see OfflinePoseGraph).
//   rosrun pose_graph pose_graph_offline <config.yaml> <bag> [--output-dir D] [--vins-folder F]
//                                        [--wall-clock-budget] [--single-thread] [--progress S]
//                                        [--load-map M] [--save-map M]
// Writes vins_result_no_loop.csv (every frame, VIO) and vins_result_loop.csv (every keyframe of
// the graph, loop-corrected) into D (default: the config's output_path). --load-map starts from
// the map in folder M as the fixed base session (as load_previous_pose_graph does, which it
// overrides); --save-map writes the final graph as a map into folder M.
#include <camera_model/config_file.h>
#include <opencv2/core.hpp>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "vins_estimator/offline/bag_runner.h"
#include "vins_estimator/offline/command_line.h"
#include "pose_graph/place_recognition/binary_vocabulary.h"
#include "pose_graph/pose_graph_params.h"
#include "offline/offline_pose_graph.h"

int main(int argc, char** argv) {
  // One OpenCV thread, as vins_offline: cheaper for small calls, and nothing left to chance.
  cv::setNumThreads(1);
  vins_estimator::offline::BagRunOptions options;
  std::string load_map, save_map;
  const std::vector<vins_estimator::offline::ValueOption> map_options = {
      {"--load-map", "M", "start from the map in folder M (fixed base session)", &load_map},
      {"--save-map", "M", "save the final graph as a map into folder M", &save_map}};
  switch (vins_estimator::offline::parseBagRunCommandLine(
      argc, argv, "pose_graph_offline", "vins_result_no_loop.csv and vins_result_loop.csv",
      map_options, &options)) {
    case vins_estimator::offline::CommandLineOutcome::kHelpShown: return 0;
    case vins_estimator::offline::CommandLineOutcome::kError: return 2;
    case vins_estimator::offline::CommandLineOutcome::kRun: break;
  }
  if (options.vins_folder.empty()) {
    const vins_estimator::offline::VinsFolderChoice choice =
        vins_estimator::offline::chooseVinsFolder(options.config_file);
    std::fprintf(stderr, "[pose_graph_offline] vins_folder %s (%s)\n", choice.folder.c_str(),
                 choice.reason.c_str());
    options.vins_folder = choice.folder;
  }

  try {
    pose_graph::PoseGraphParams params = pose_graph::loadPoseGraphParams(options.config_file);
    // The launch file's node parameters: every keyframe, no display shift.
    pose_graph::applyNodeParams(options.vins_folder, 0, 0.0, 0.0, 0.0, &params);
    // Both CSVs in one folder: --output-dir (the runner creates it) or output_path.
    std::string output_dir = options.output_dir.empty() ? params.output_path : options.output_dir;
    if (output_dir.back() != '/') output_dir += '/';
    params.result_csv = output_dir + "vins_result_loop.csv";
    pose_graph::offline::OfflinePoseGraph pose_graph(params, load_map);
    options.on_keyframe = [&pose_graph](const vins_estimator::offline::KeyframeWithImage& kf) {
      return pose_graph.addKeyframe(kf);
    };
    if (params.fast_relocalization) {
      options.on_relocalization = [&pose_graph](const vins_estimator::RelocalizationResult& r) {
        pose_graph.updateLoop(r);
      };
    }
    vins_estimator::offline::BagRunner runner(options);
    std::fprintf(stderr, "[pose_graph_offline] %s -> %s, %s (loop closure %s)\n",
                 options.bag_path.c_str(), runner.estimatorParams().result_csv.c_str(),
                 params.result_csv.c_str(), params.loop_closure ? "on" : "off");
    const vins_estimator::offline::RunSummary summary = runner.run();
    pose_graph.writeResult();
    if (!save_map.empty()) pose_graph.saveMap(save_map);
    vins_estimator::offline::printSummary(summary, stdout);
    pose_graph::offline::printLoopSummary(pose_graph.stats(), stdout);
    const std::string nothing = summary.nothingProcessedReason();
    if (!nothing.empty()) {
      std::fprintf(stderr, "pose_graph_offline: %s\n", nothing.c_str());
      return 1;
    }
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
