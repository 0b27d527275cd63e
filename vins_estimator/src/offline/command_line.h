// The command line the offline executables share (vins_offline, pose_graph_offline):
//   <program> <config.yaml> <bag> [--output-dir D] [--vins-folder F] [--wall-clock-budget]
//             [--single-thread] [--progress S]
#pragma once

#include <cstdio>
#include <string>

#include "offline/bag_runner.h"

namespace vins_estimator {
namespace offline {

enum class CommandLineOutcome { kRun, kHelpShown, kError };

// Fills `options` from argv. Prints the usage to `out` for -h/--help, and a one-line reason plus
// the usage to `err` for a bad command line. `outputs` says what --output-dir receives.
CommandLineOutcome parseBagRunCommandLine(int argc, char** argv, const std::string& program,
                                          const std::string& outputs, BagRunOptions* options,
                                          std::FILE* out = stdout, std::FILE* err = stderr);

// The folder two above the config's (the repository root for config/<name>/<file>.yaml): where
// config/fisheye_mask.jpg and support_files/ are found when --vins-folder is not given.
std::string defaultVinsFolder(const std::string& config_file);

}  // namespace offline
}  // namespace vins_estimator
