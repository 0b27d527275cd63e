#include "vins_estimator/offline/command_line.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <utility>
#include <vector>

namespace vins_estimator {
namespace offline {

namespace {

void printUsage(const std::string& program, const std::string& outputs,
                const std::vector<ValueOption>& extra, std::FILE* out) {
  const std::string indent(program.size() + 8, ' ');
  std::string extra_flags;
  for (const ValueOption& option : extra) {
    extra_flags += " [" + option.flag + " " + option.metavar + "]";
  }
  std::fprintf(out,
               "usage: %s <config.yaml> <bag> [--output-dir D] [--vins-folder F]\n"
               "%s[--wall-clock-budget] [--single-thread] [--progress S] [--initialization-log F]\n"
               "%s[--covariance-log F]\n"
               "  --output-dir D        write %s there instead of the config's output_path\n"
               "  --vins-folder F       folder holding config/fisheye_mask.jpg and support_files/ "
               "(default: two folders above the config's if it has config/ or support_files/, "
               "else the project's own)\n"
               "  --wall-clock-budget   bound each solve by max_solver_time like the node (runs "
               "then depend on the machine's load)\n"
               "  --single-thread       track and estimate on one thread (same results, slower)\n"
               "  --progress S          a progress line every S seconds of bag (0: none; "
               "default 10)\n"
               "  --initialization-log F  CSV of the initialization attempts (reasons), the "
               "accepted windows' states and each alignment's scale, std and positions\n"
               "  --covariance-log F    CSV of each frame's state covariance (what the node "
               "publishes with odometry)\n",
               program.c_str(), indent.c_str(), indent.c_str(), outputs.c_str());
  if (!extra_flags.empty()) std::fprintf(out, "%s%s\n", indent.c_str(), extra_flags.c_str() + 1);
  for (const ValueOption& option : extra) {
    std::fprintf(out, "  %s %s  %s\n", option.flag.c_str(), option.metavar.c_str(),
                 option.usage.c_str());
  }
}

}  // namespace

CommandLineOutcome parseBagRunCommandLine(int argc, char** argv, const std::string& program,
                                          const std::string& outputs, BagRunOptions* options,
                                          std::FILE* out, std::FILE* err) {
  return parseBagRunCommandLine(argc, argv, program, outputs, {}, options, out, err);
}

CommandLineOutcome parseBagRunCommandLine(int argc, char** argv, const std::string& program,
                                          const std::string& outputs,
                                          const std::vector<ValueOption>& extra,
                                          BagRunOptions* options, std::FILE* out,
                                          std::FILE* err) {
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    const auto own = std::find_if(extra.begin(), extra.end(),
                                  [&](const ValueOption& option) { return option.flag == arg; });
    if (own != extra.end()) {
      if (!has_value) {
        std::fprintf(err, "%s: %s needs a value\n", program.c_str(), arg.c_str());
        return CommandLineOutcome::kError;
      }
      *own->value = argv[++i];
    } else if (arg == "--output-dir" || arg == "--vins-folder" || arg == "--progress" ||
        arg == "--initialization-log" || arg == "--covariance-log") {
      if (!has_value) {
        std::fprintf(err, "%s: %s needs a value\n", program.c_str(), arg.c_str());
        return CommandLineOutcome::kError;
      }
      const std::string value = argv[++i];
      if (arg == "--output-dir") {
        options->output_dir = value;
      } else if (arg == "--vins-folder") {
        options->vins_folder = value;
      } else if (arg == "--initialization-log") {
        options->initialization_log = value;
      } else if (arg == "--covariance-log") {
        options->covariance_log = value;
      } else {
        char* end = nullptr;
        options->progress_interval = std::strtod(value.c_str(), &end);
        if (end == value.c_str() || *end != '\0') {
          std::fprintf(err, "%s: --progress needs a number of seconds, got '%s'\n",
                       program.c_str(), value.c_str());
          return CommandLineOutcome::kError;
        }
      }
    } else if (arg == "--wall-clock-budget") {
      options->wall_clock_solver_budget = true;
    } else if (arg == "--single-thread") {
      options->pipelined = false;
    } else if (arg == "-h" || arg == "--help") {
      printUsage(program, outputs, extra, out);
      return CommandLineOutcome::kHelpShown;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(err, "%s: unknown option '%s'\n", program.c_str(), arg.c_str());
      printUsage(program, outputs, extra, err);
      return CommandLineOutcome::kError;
    } else {
      positional.push_back(arg);
    }
  }
  if (positional.size() != 2) {
    printUsage(program, outputs, extra, err);
    return CommandLineOutcome::kError;
  }
  options->config_file = positional[0];
  options->bag_path = positional[1];
  return CommandLineOutcome::kRun;
}

namespace {

bool looksLikeVinsFolder(const std::filesystem::path& folder) {
  std::error_code ec;
  return std::filesystem::is_directory(folder / "config", ec) ||
         std::filesystem::is_directory(folder / "support_files", ec);
}

}  // namespace

VinsFolderChoice chooseVinsFolder(const std::string& config_file, const std::string& given) {
  if (!given.empty()) return {given, "from --vins-folder"};
  const std::filesystem::path grandparent =
      std::filesystem::absolute(config_file).parent_path().parent_path().parent_path();
  if (looksLikeVinsFolder(grandparent)) {
    return {grandparent.string(), "two folders above the config's"};
  }
  const std::string why_not = "'" + grandparent.string() + "' (two above the config's) has no " +
                              "config/ or support_files/";
  // Compiled in by CMake: where this build's sources and install space are.
  for (const auto& [folder, what] : {std::pair<std::string, std::string>{VINS_SOURCE_FOLDER,
                                                                           "source tree"},
                                     {VINS_INSTALLED_FOLDER, "install space"}}) {
    if (looksLikeVinsFolder(folder)) return {folder, "the project's " + what + ": " + why_not};
  }
  return {grandparent.string(), why_not + ", nor do the project's source tree or install space"};
}

std::string defaultVinsFolder(const std::string& config_file) {
  return chooseVinsFolder(config_file).folder;
}

}  // namespace offline
}  // namespace vins_estimator
