// The offline executables' shared command line.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "vins_estimator/offline/command_line.h"

namespace vins_estimator {
namespace offline {
namespace {

CommandLineOutcome parse(std::vector<std::string> args, BagRunOptions* options) {
  args.insert(args.begin(), "vins_offline");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::FILE* sink = std::tmpfile();
  const CommandLineOutcome outcome =
      parseBagRunCommandLine(static_cast<int>(argv.size()), argv.data(), "vins_offline",
                             "vins_result_no_loop.csv", options, sink, sink);
  std::fclose(sink);
  return outcome;
}

TEST(CommandLine, ReadsEveryOption) {
  BagRunOptions options;
  ASSERT_EQ(parse({"cfg.yaml", "run.bag", "--output-dir", "/tmp/o", "--vins-folder", "/v",
                   "--wall-clock-budget", "--single-thread", "--progress", "2.5",
                   "--initialization-log", "/tmp/init.csv"},
                  &options),
            CommandLineOutcome::kRun);
  EXPECT_EQ(options.config_file, "cfg.yaml");
  EXPECT_EQ(options.bag_path, "run.bag");
  EXPECT_EQ(options.output_dir, "/tmp/o");
  EXPECT_EQ(options.vins_folder, "/v");
  EXPECT_TRUE(options.wall_clock_solver_budget);
  EXPECT_FALSE(options.pipelined);
  EXPECT_DOUBLE_EQ(options.progress_interval, 2.5);
  EXPECT_EQ(options.initialization_log, "/tmp/init.csv");
}

TEST(CommandLine, DefaultsArePipelinedWithoutWallClockBudget) {
  BagRunOptions options;
  ASSERT_EQ(parse({"cfg.yaml", "run.bag"}, &options), CommandLineOutcome::kRun);
  EXPECT_TRUE(options.pipelined);
  EXPECT_FALSE(options.wall_clock_solver_budget);
}

TEST(CommandLine, RefusesBadCommandLines) {
  BagRunOptions options;
  EXPECT_EQ(parse({"cfg.yaml"}, &options), CommandLineOutcome::kError) << "one positional";
  EXPECT_EQ(parse({"a", "b", "c"}, &options), CommandLineOutcome::kError) << "three positionals";
  EXPECT_EQ(parse({"a", "b", "--progress", "soon"}, &options), CommandLineOutcome::kError);
  EXPECT_EQ(parse({"a", "b", "--output-dir"}, &options), CommandLineOutcome::kError);
  EXPECT_EQ(parse({"a", "b", "--initialization-log"}, &options), CommandLineOutcome::kError);
  EXPECT_EQ(parse({"a", "b", "--fast"}, &options), CommandLineOutcome::kError);
  EXPECT_EQ(parse({"--help"}, &options), CommandLineOutcome::kHelpShown);
}

TEST(CommandLine, DefaultVinsFolderIsTwoAboveTheConfigFolderInTheOriginalsLayout) {
  const VinsFolderChoice choice =
      chooseVinsFolder(std::string(VINS_REPO_DIR) + "/config/euroc/euroc_config.yaml");
  std::printf("  figure: repository config -> %s (%s)\n", choice.folder.c_str(),
              choice.reason.c_str());
  EXPECT_EQ(std::filesystem::path(choice.folder), std::filesystem::path(VINS_REPO_DIR));
  EXPECT_NE(choice.reason.find("two folders above"), std::string::npos);

  // A user's own tree with config/ (no support_files/) counts too.
  const std::filesystem::path user = std::filesystem::temp_directory_path() / "vins_folder_user";
  std::filesystem::create_directories(user / "config" / "mine");
  EXPECT_EQ(defaultVinsFolder((user / "config/mine/cfg.yaml").string()), user.string());
  std::filesystem::remove_all(user);
}

TEST(CommandLine, ConfigOutsideAProjectTreeUsesTheProjectsOwnFolder) {
  // /tmp/x.yaml: two above is "/", which has neither config/ nor support_files/ (the original's
  // rule gave "//config/fisheye_mask.jpg").
  const VinsFolderChoice choice = chooseVinsFolder("/tmp/x.yaml");
  std::printf("  figure: /tmp/x.yaml -> %s (%s)\n", choice.folder.c_str(), choice.reason.c_str());
  EXPECT_EQ(std::filesystem::path(choice.folder), std::filesystem::path(VINS_REPO_DIR));
  EXPECT_NE(choice.reason.find("source tree"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(choice.folder) / "support_files"));
}

TEST(CommandLine, GivenVinsFolderWins) {
  const VinsFolderChoice choice = chooseVinsFolder("/tmp/x.yaml", "/somewhere");
  EXPECT_EQ(choice.folder, "/somewhere");
  EXPECT_NE(choice.reason.find("--vins-folder"), std::string::npos);
}

}  // namespace
}  // namespace offline
}  // namespace vins_estimator
