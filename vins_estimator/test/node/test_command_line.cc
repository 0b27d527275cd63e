// The offline executables' shared command line.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "offline/command_line.h"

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
                   "--wall-clock-budget", "--single-thread", "--progress", "2.5"},
                  &options),
            CommandLineOutcome::kRun);
  EXPECT_EQ(options.config_file, "cfg.yaml");
  EXPECT_EQ(options.bag_path, "run.bag");
  EXPECT_EQ(options.output_dir, "/tmp/o");
  EXPECT_EQ(options.vins_folder, "/v");
  EXPECT_TRUE(options.wall_clock_solver_budget);
  EXPECT_FALSE(options.pipelined);
  EXPECT_DOUBLE_EQ(options.progress_interval, 2.5);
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
  EXPECT_EQ(parse({"a", "b", "--fast"}, &options), CommandLineOutcome::kError);
  EXPECT_EQ(parse({"--help"}, &options), CommandLineOutcome::kHelpShown);
}

TEST(CommandLine, DefaultVinsFolderIsTwoAboveTheConfigFolder) {
  EXPECT_EQ(defaultVinsFolder("/repo/config/euroc/euroc_config.yaml"), "/repo");
}

}  // namespace
}  // namespace offline
}  // namespace vins_estimator
