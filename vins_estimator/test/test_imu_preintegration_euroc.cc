// Preintegration on the REAL V1_01_easy IMU stream against its corrected ground truth: after a
// least-squares constant gyro bias, the preintegrated rotation over every 0.5 s ground-truth
// interval of the whole sequence must agree with the ground-truth relative rotation.
#include "vins_estimator/imu_preintegration.h"

#include "vins_estimator/so3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace vins_estimator {
namespace {

const std::string kDataDir = VINS_SHARED_DATA_DIR;
const std::string kImuCsv = kDataDir + "/euroc_v101_micro/mav0/imu0/data.csv";
const std::string kGroundTruth = kDataDir + "/euroc_gt/V1_01_easy.txt";
const Eigen::Vector3d kGravity(0.0, 0.0, 9.81);

struct ImuReading {
  long double t;  // s (long double: EuRoC stamps are ~1.4e9 s)
  Eigen::Vector3d acc, gyr;
};
struct GroundTruthPose {
  long double t;
  Eigen::Quaterniond q;  // body (IMU) -> world
};

std::vector<ImuReading> loadImu(const std::string& path) {
  std::vector<ImuReading> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string field;
    std::vector<std::string> fields;
    while (std::getline(ss, field, ',')) fields.push_back(field);
    if (fields.size() != 7) continue;
    ImuReading r;
    r.t = std::stoll(fields[0]) * 1e-9L;
    r.gyr = Eigen::Vector3d(std::stod(fields[1]), std::stod(fields[2]), std::stod(fields[3]));
    r.acc = Eigen::Vector3d(std::stod(fields[4]), std::stod(fields[5]), std::stod(fields[6]));
    out.push_back(r);
  }
  return out;
}

std::vector<GroundTruthPose> loadGroundTruth(const std::string& path) {
  std::vector<GroundTruthPose> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string t;
    double tx, ty, tz, qx, qy, qz, qw;
    if (!(ss >> t >> tx >> ty >> tz >> qx >> qy >> qz >> qw)) continue;
    out.push_back({std::stold(t), Eigen::Quaterniond(qw, qx, qy, qz).normalized()});
  }
  return out;
}

ImuReading interpolate(const ImuReading& a, const ImuReading& b, long double t) {
  const double s = static_cast<double>((t - a.t) / (b.t - a.t));
  return {t, (1.0 - s) * a.acc + s * b.acc, (1.0 - s) * a.gyr + s * b.gyr};
}

// Preintegrates [t0, t1] with samples interpolated at both ends; `first` is the index of the
// first reading with t > t0 (advanced by the caller across consecutive intervals).
ImuPreintegration preintegrateInterval(const std::vector<ImuReading>& imu, size_t first,
                                       long double t0, long double t1, const Eigen::Vector3d& bg) {
  const ImuReading start = interpolate(imu[first - 1], imu[first], t0);
  ImuPreintegration pre(start.acc, start.gyr, Eigen::Vector3d::Zero(), bg, ImuNoise(), kGravity);
  long double t_prev = t0;
  size_t k = first;
  for (; k < imu.size() && imu[k].t < t1; ++k) {
    pre.push(static_cast<double>(imu[k].t - t_prev), imu[k].acc, imu[k].gyr);
    t_prev = imu[k].t;
  }
  const ImuReading end = interpolate(imu[k - 1], imu[k], t1);
  pre.push(static_cast<double>(t1 - t_prev), end.acc, end.gyr);
  return pre;
}

struct Interval {
  size_t first_imu;
  long double t0, t1;
  Eigen::Quaterniond relative;  // ground truth q0^-1 q1
};

TEST(ImuPreintegrationEuroc, RotationMatchesGroundTruthOverWholeSequence) {
  if (!std::filesystem::exists(kImuCsv) || !std::filesystem::exists(kGroundTruth)) {
    GTEST_SKIP() << "EuRoC data not found under " << kDataDir;
  }
  const std::vector<ImuReading> imu = loadImu(kImuCsv);
  const std::vector<GroundTruthPose> gt = loadGroundTruth(kGroundTruth);
  ASSERT_GT(imu.size(), 20000u);
  ASSERT_GT(gt.size(), 2000u);

  // Non-overlapping 0.5 s intervals (10 ground-truth poses at 20 Hz) covered by the IMU.
  std::vector<Interval> intervals;
  size_t imu_index = 1;
  for (size_t k = 0; k + 10 < gt.size(); k += 10) {
    const long double t0 = gt[k].t, t1 = gt[k + 10].t;
    if (t0 <= imu.front().t || t1 >= imu.back().t) continue;
    while (imu[imu_index].t <= t0) ++imu_index;
    intervals.push_back({imu_index, t0, t1, gt[k].q.conjugate() * gt[k + 10].q});
  }
  ASSERT_GT(intervals.size(), 250u);

  // Gauss-Newton on a constant gyro bias: r_k(bg) = Log(gamma_k(bg)^-1 q_rel,k), dr/dbg ~ -Jq.
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  for (int iteration = 0; iteration < 3; ++iteration) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const Interval& in : intervals) {
      const ImuPreintegration pre = preintegrateInterval(imu, in.first_imu, in.t0, in.t1, bg);
      const Eigen::Vector3d r = logQuaternion(pre.deltaQ().conjugate() * in.relative);
      const Eigen::Matrix3d J = pre.dqDbg();
      H += J.transpose() * J;
      b += J.transpose() * r;
    }
    bg += H.ldlt().solve(b);
  }

  double sum_sq = 0.0, worst = 0.0;
  for (const Interval& in : intervals) {
    const ImuPreintegration pre = preintegrateInterval(imu, in.first_imu, in.t0, in.t1, bg);
    const double error_deg =
        logQuaternion(pre.deltaQ().conjugate() * in.relative).norm() * 180.0 / M_PI;
    sum_sq += error_deg * error_deg;
    worst = std::max(worst, error_deg);
  }
  const double rms = std::sqrt(sum_sq / intervals.size());
  std::printf("  figure: estimated gyro bias = (%.5f, %.5f, %.5f) rad/s over %zu intervals\n",
              bg.x(), bg.y(), bg.z(), intervals.size());
  std::printf("  figure: max 0.5 s rotation error = %.3f deg\n", worst);
  std::printf("  figure: RMS 0.5 s rotation error = %.4f deg (threshold 0.2)\n", rms);
  EXPECT_LT(rms, 0.2);
  // Sanity: EuRoC's own estimate of this sequence's gyro bias is about (-0.002, 0.021, 0.077).
  EXPECT_LT((bg - Eigen::Vector3d(-0.002, 0.021, 0.077)).norm(), 0.01);
}

}  // namespace
}  // namespace vins_estimator
