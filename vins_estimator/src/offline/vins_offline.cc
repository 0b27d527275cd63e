// vins_offline: runs feature tracker + estimator on a bag in one process, without roscore.
//   rosrun vins_estimator vins_offline <config.yaml> <bag> [--output-dir D] [--vins-folder F]
//                                      [--wall-clock-budget] [--single-thread] [--progress S]
#include <camera_model/config_file.h>
#include <opencv2/core.hpp>

#include <cstdio>
#include <stdexcept>

#include "vins_estimator/offline/bag_runner.h"
#include "vins_estimator/offline/command_line.h"
#include "vins_estimator/heap_retention.h"

int main(int argc, char** argv) {
  // The tracker's OpenCV calls are small: a thread pool costs more CPU (its workers spin between
  // jobs) than it saves in wall time, and one thread keeps the run simple to reason about.
  cv::setNumThreads(1);
  vins_estimator::retainFreedHeapMemory();
  vins_estimator::offline::BagRunOptions options;
  switch (vins_estimator::offline::parseBagRunCommandLine(argc, argv, "vins_offline",
                                                          "vins_result_no_loop.csv", &options)) {
    case vins_estimator::offline::CommandLineOutcome::kHelpShown: return 0;
    case vins_estimator::offline::CommandLineOutcome::kError: return 2;
    case vins_estimator::offline::CommandLineOutcome::kRun: break;
  }
  try {
    vins_estimator::offline::BagRunner runner(options);
    std::fprintf(stderr, "[vins_offline] %s -> %s\n", options.bag_path.c_str(),
                 runner.estimatorParams().result_csv.c_str());
    const vins_estimator::offline::RunSummary summary = runner.run();
    vins_estimator::offline::printSummary(summary, stdout);
    const std::string nothing = summary.nothingProcessedReason();
    if (!nothing.empty()) {
      std::fprintf(stderr, "vins_offline: %s\n", nothing.c_str());
      return 1;
    }
  } catch (const camera_model::ConfigError& e) {
    std::fprintf(stderr, "vins_offline: bad configuration: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vins_offline: %s\n", e.what());
    return 1;
  }
  return 0;
}
