// The command line the offline executables share (vins_offline, pose_graph_offline):
//   <program> <config.yaml> <bag> [--output-dir D] [--vins-folder F] [--wall-clock-budget]
//             [--single-thread] [--progress S] [--initialization-log F] [--covariance-log F]
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "vins_estimator/offline/bag_runner.h"

namespace vins_estimator {
namespace offline {

enum class CommandLineOutcome { kRun, kHelpShown, kError };

// An option of one program only, taking a value (pose_graph_offline's --save-map D, say).
struct ValueOption {
  std::string flag;     // "--save-map"
  std::string metavar;  // "D"
  std::string usage;    // one line for the usage text
  std::string* value;   // receives the value when given
};

// Fills `options` from argv. Prints the usage to `out` for -h/--help, and a one-line reason plus
// the usage to `err` for a bad command line. `outputs` says what --output-dir receives.
CommandLineOutcome parseBagRunCommandLine(int argc, char** argv, const std::string& program,
                                          const std::string& outputs, BagRunOptions* options,
                                          std::FILE* out = stdout, std::FILE* err = stderr);
// The same with the program's own options `extra`.
CommandLineOutcome parseBagRunCommandLine(int argc, char** argv, const std::string& program,
                                          const std::string& outputs,
                                          const std::vector<ValueOption>& extra,
                                          BagRunOptions* options, std::FILE* out = stdout,
                                          std::FILE* err = stderr);

// The folder holding config/fisheye_mask.jpg and support_files/ when --vins-folder is not given,
// and why it was chosen (for a log line).
struct VinsFolderChoice {
  std::string folder;
  std::string reason;
};

// The original's layout first: two folders above the config's (the repository root for
// config/<name>/<file>.yaml) when that folder has config/ or support_files/. Otherwise (a config in
// /tmp, say) the project's own folders: this build's source tree, then its install space
// (share/vins_mono). `given` (the --vins-folder value) wins when not empty.
VinsFolderChoice chooseVinsFolder(const std::string& config_file, const std::string& given = "");
// chooseVinsFolder(config_file).folder.
std::string defaultVinsFolder(const std::string& config_file);

}  // namespace offline
}  // namespace vins_estimator
