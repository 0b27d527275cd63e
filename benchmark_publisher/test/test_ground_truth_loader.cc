#include "benchmark_publisher/ground_truth_loader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "test_utils.h"

namespace benchmark_publisher {
namespace {

using test::writeTemporaryFile;

const char* const kEurocHeader =
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
    "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
    "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
    "b_a_RS_S_z [m s^-2]\n";

TEST(GroundTruthLoader, ParsesEurocCsvWithNanosecondsAndVelocity) {
  const std::string path = writeTemporaryFile(
      "data.csv", std::string(kEurocHeader) +
                      "1403715524907143168,0.5,1.9,0.97,0.161996,0.789985,-0.205376,0.554528,"
                      "-0.1,0.2,-0.3,0,0,0,0,0,0\n"
                      "1403715524912143104,0.6,2.0,0.98,1,0,0,0,0.1,0.2,0.3,0,0,0,0,0,0\n");
  const GroundTruthFile file = loadGroundTruthFile(path);
  ASSERT_EQ(file.samples.size(), 2u);
  EXPECT_EQ(file.format, GroundTruthFormat::kEurocCsv);
  EXPECT_TRUE(file.has_velocity);
  EXPECT_EQ(file.skipped_line_count, 0u);
  const double time_error = std::abs(file.samples[0].time - 1403715524.907143168);
  std::printf("  figure: ns stamp parse error = %.2e s (threshold 1e-6)\n", time_error);
  EXPECT_LT(time_error, 1e-6);
  EXPECT_NEAR(file.samples[0].orientation.w(), 0.161996, 1e-5);  // w first in EuRoC
  EXPECT_NEAR(file.samples[0].orientation.x(), 0.789985, 1e-5);
  EXPECT_DOUBLE_EQ(file.samples[0].velocity.z(), -0.3);
}

TEST(GroundTruthLoader, ParsesTumText) {
  const std::string path = writeTemporaryFile(
      "gt.txt", "# timestamp(s) tx ty tz qx qy qz qw\n"
                "1403636580.83856 4.688319 -1.786938 0.783338 -0.153029 -0.827383 -0.082152 0.534108\n"
                "1403636580.84356 4.688177 -1.786770 0.787350 -0.152990 -0.826976 -0.082863 0.534640\n");
  const GroundTruthFile file = loadGroundTruthFile(path);
  ASSERT_EQ(file.samples.size(), 2u);
  EXPECT_EQ(file.format, GroundTruthFormat::kTum);
  EXPECT_FALSE(file.has_velocity);
  EXPECT_NEAR(file.samples[1].time, 1403636580.84356, 1e-6);
  EXPECT_NEAR(file.samples[1].position.z(), 0.787350, 1e-12);
  EXPECT_NEAR(file.samples[0].orientation.w(), 0.534108, 1e-5);  // w last in TUM
  EXPECT_NEAR(file.samples[0].orientation.x(), -0.153029, 1e-5);
}

TEST(GroundTruthLoader, SkipsBadLinesAndNamesFileAndLine) {
  const std::string path = writeTemporaryFile(
      "bad.txt", "# header\n"
                 "1.0 0 0 0 0 0 0 1\n"
                 "1.1 0 0 zero 0 0 0 1\n"   // line 3: non-numeric
                 "1.2 0 0 nan 0 0 0 1\n"    // line 4: NaN
                 "1.3 0 0 0 0 0 0\n"        // line 5: 7 fields
                 "1.4 0 0 0 0 0 0 2\n"      // line 6: not a unit quaternion
                 "0.5 0 0 0 0 0 0 1\n"      // line 7: time going backwards
                 "1.5 1 0 0 0 0 0 1\n"
                 "1.6 1 0 0 0 0 0 1\n");     // line 9: beyond the kept messages, still counted
  const GroundTruthFile file = loadGroundTruthFile(path);
  std::printf("  figure: skipped lines = %zu (threshold 5)\n", file.skipped_line_count);
  EXPECT_EQ(file.samples.size(), 3u);
  EXPECT_EQ(file.skipped_line_count, 5u);
  ASSERT_EQ(file.skipped_line_messages.size(), kMaxSkippedLineMessages);
  EXPECT_NE(file.skipped_line_messages[0].find(path + ":3: non-numeric"), std::string::npos);
  EXPECT_NE(file.skipped_line_messages[1].find(":4: non-numeric, NaN"), std::string::npos);
  EXPECT_NE(file.skipped_line_messages[2].find(":5: expected 8 fields"), std::string::npos);
  EXPECT_NE(file.skipped_line_messages[3].find(":6: quaternion norm"), std::string::npos);
  EXPECT_NE(file.skipped_line_messages[4].find(":7: time"), std::string::npos);
}

TEST(GroundTruthLoader, ThrowsForMissingEmptyAndAllBadFiles) {
  EXPECT_THROW(loadGroundTruthFile("/nonexistent/gt.csv"), GroundTruthError);
  const std::string empty = writeTemporaryFile("empty.csv", "");
  EXPECT_THROW(loadGroundTruthFile(empty), GroundTruthError);
  const std::string garbage = writeTemporaryFile("garbage.csv", "a,b,c,d,e,f,g,h\n");
  try {
    loadGroundTruthFile(garbage);
    FAIL() << "no exception for a file without valid samples";
  } catch (const GroundTruthError& error) {
    EXPECT_NE(std::string(error.what()).find("no valid sample"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find(garbage + ":1"), std::string::npos);
  }
}

TEST(GroundTruthLoader, ResolvesTheOtherExtension) {
  const std::string txt = writeTemporaryFile("sequence.txt", "1.0 0 0 0 0 0 0 1\n");
  const std::string csv = txt.substr(0, txt.size() - 4) + ".csv";
  EXPECT_EQ(resolveGroundTruthPath(txt), txt);
  EXPECT_EQ(resolveGroundTruthPath(csv), txt);
  try {
    resolveGroundTruthPath("/nonexistent/MH_01_easy.csv");
    FAIL() << "no exception for a missing ground truth";
  } catch (const GroundTruthError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("/nonexistent/MH_01_easy.csv"), std::string::npos);
    EXPECT_NE(message.find("/nonexistent/MH_01_easy.txt"), std::string::npos);
  }
}

TEST(GroundTruthLoader, RealEurocCsvAndTumTextAgree) {
  const std::string folder = test::groundTruthDir();
  const std::string csv_path = folder + "/V1_02_medium.csv";
  const std::string txt_path = folder + "/V1_02_medium.txt";
  if (!test::fileExists(csv_path) || !test::fileExists(txt_path)) {
    GTEST_SKIP() << "real ground truth not found in " << folder;
  }
  const GroundTruthFile csv = loadGroundTruthFile(csv_path);
  const GroundTruthFile txt = loadGroundTruthFile(txt_path);
  EXPECT_EQ(csv.skipped_line_count, 0u);
  EXPECT_EQ(txt.skipped_line_count, 0u);
  ASSERT_EQ(csv.samples.size(), txt.samples.size());
  double max_time = 0.0, max_position = 0.0, max_angle = 0.0;
  for (std::size_t i = 0; i < csv.samples.size(); ++i) {
    max_time = std::max(max_time, std::abs(csv.samples[i].time - txt.samples[i].time));
    max_position = std::max(
        max_position, (csv.samples[i].position - txt.samples[i].position).cwiseAbs().maxCoeff());
    max_angle = std::max(max_angle, csv.samples[i].orientation.angularDistance(
                                        txt.samples[i].orientation));
  }
  std::printf("  figure: V1_02_medium csv vs txt: %zu samples, max time diff = %.2e s "
              "(threshold 1e-5), position = %.2e m (threshold 1e-6), angle = %.2e rad "
              "(threshold 1e-6)\n",
              csv.samples.size(), max_time, max_position, max_angle);
  EXPECT_GT(csv.samples.size(), 16000u);
  EXPECT_LT(max_time, 1e-5);  // the text file has 5 decimals
  EXPECT_LT(max_position, 1e-6);
  EXPECT_LT(max_angle, 1e-6);
}

}  // namespace
}  // namespace benchmark_publisher
