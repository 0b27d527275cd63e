// vins_offline: runs feature tracker + estimator on a bag in one process, without roscore.
//   rosrun vins_estimator vins_offline <config.yaml> <bag> [--output-dir D] [--vins-folder F]
//                                      [--wall-clock-budget] [--single-thread] [--progress S]
#include <camera_model/config_file.h>
#include <opencv2/core.hpp>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "offline/bag_runner.h"

namespace {

void printUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: vins_offline <config.yaml> <bag> [--output-dir D] [--vins-folder F]\n"
               "                    [--wall-clock-budget] [--single-thread] [--progress S]\n"
               "  --output-dir D        write vins_result_no_loop.csv there instead of the "
               "config's output_path\n"
               "  --vins-folder F       folder holding config/fisheye_mask.jpg (default: two "
               "folders above the config's)\n"
               "  --wall-clock-budget   bound each solve by max_solver_time like the node (runs "
               "then depend on the machine's load)\n"
               "  --single-thread       track and estimate on one thread (same results, slower)\n"
               "  --progress S          a progress line every S seconds of bag (0: none; "
               "default 10)\n");
}

}  // namespace

int main(int argc, char** argv) {
  // The tracker's OpenCV calls are small: a thread pool costs more CPU (its workers spin between
  // jobs) than it saves in wall time, and one thread keeps the run simple to reason about.
  cv::setNumThreads(1);
  vins_estimator::offline::BagRunOptions options;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "vins_offline: %s needs a value\n", name);
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--output-dir") {
      options.output_dir = value("--output-dir");
    } else if (arg == "--vins-folder") {
      options.vins_folder = value("--vins-folder");
    } else if (arg == "--wall-clock-budget") {
      options.wall_clock_solver_budget = true;
    } else if (arg == "--single-thread") {
      options.pipelined = false;
    } else if (arg == "--progress") {
      const std::string text = value("--progress");
      char* end = nullptr;
      options.progress_interval = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0') {
        std::fprintf(stderr, "vins_offline: --progress needs a number of seconds, got '%s'\n",
                     text.c_str());
        return 2;
      }
    } else if (arg == "-h" || arg == "--help") {
      printUsage(stdout);
      return 0;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "vins_offline: unknown option '%s'\n", arg.c_str());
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
  try {
    vins_estimator::offline::BagRunner runner(options);
    std::fprintf(stderr, "[vins_offline] %s -> %s\n", options.bag_path.c_str(),
                 runner.estimatorParams().result_csv.c_str());
    const vins_estimator::offline::RunSummary summary = runner.run();
    vins_estimator::offline::printSummary(summary, stdout);
  } catch (const camera_model::ConfigError& e) {
    std::fprintf(stderr, "vins_offline: bad configuration: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vins_offline: %s\n", e.what());
    return 1;
  }
  return 0;
}
