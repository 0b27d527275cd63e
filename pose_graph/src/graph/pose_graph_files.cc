#include "pose_graph/pose_graph_files.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace pose_graph {

namespace {

constexpr const char* kFormatTag = "vins_pose_graph_format";
constexpr int kFormatVersion = 1;
// index stamp_ns sequence | p_vio(3) q_vio(w x y z) | p(3) q(w x y z) |
// has_loop old_index relative_t(3) relative_q(w x y z) relative_yaw inliers
constexpr int kValuesPerLine = 3 + 7 + 7 + 2 + 7 + 2;

void writeOrThrow(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::out | std::ios::trunc);
    if (!out.is_open()) throw PoseGraphFileError("cannot open '" + temporary + "' for writing");
    out << text;
    out.flush();
    if (!out.good()) throw PoseGraphFileError("cannot write '" + temporary + "'");
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) throw PoseGraphFileError("cannot rename '" + temporary + "' to '" + path + "'");
}

void putVector(std::ostream& out, const Eigen::Vector3d& v) {
  out << ' ' << v.x() << ' ' << v.y() << ' ' << v.z();
}

void putQuaternion(std::ostream& out, const Eigen::Quaterniond& q) {
  out << ' ' << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
}

Eigen::Quaterniond quaternionOrThrow(const double* wxyz, const std::string& where) {
  const Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  if (std::abs(q.norm() - 1.0) > 1e-6) {
    throw PoseGraphFileError(where + ": quaternion of norm " + std::to_string(q.norm()));
  }
  return q.normalized();
}

}  // namespace

std::string formatLoopResultLine(const GraphKeyframe& kf) {
  const Eigen::Quaterniond q = kf.q.normalized();
  const auto print = [&](char* buffer, size_t size) {
    return std::snprintf(buffer, size, "%" PRId64 ",%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,",
                         kf.stamp_ns, kf.p.x(), kf.p.y(), kf.p.z(), q.w(), q.x(), q.y(), q.z());
  };
  std::string line(static_cast<size_t>(print(nullptr, 0)) + 1, '\0');
  line.resize(static_cast<size_t>(print(line.data(), line.size())));
  return line;
}

void writeLoopResultCsv(const std::string& path, const std::vector<GraphKeyframe>& keyframes) {
  std::string text;
  text.reserve(keyframes.size() * 80);
  for (const GraphKeyframe& kf : keyframes) text += formatLoopResultLine(kf) + '\n';
  writeOrThrow(path, text);
}

void savePoseGraph(const std::string& path, const std::vector<GraphKeyframe>& keyframes) {
  std::ostringstream out;
  out.precision(17);
  out << kFormatTag << ' ' << kFormatVersion << '\n'
      << "# index stamp_ns sequence p_vio(x y z) q_vio(w x y z) p(x y z) q(w x y z) has_loop "
         "old_index relative_t(x y z) relative_q(w x y z) relative_yaw(rad) inliers\n"
      << "keyframes " << keyframes.size() << '\n';
  for (const GraphKeyframe& kf : keyframes) {
    out << kf.index << ' ' << kf.stamp_ns << ' ' << kf.sequence;
    putVector(out, kf.p_vio);
    putQuaternion(out, kf.q_vio);
    putVector(out, kf.p);
    putQuaternion(out, kf.q);
    out << ' ' << (kf.has_loop ? 1 : 0) << ' ' << (kf.has_loop ? kf.loop.old_index : -1);
    putVector(out, kf.loop.relative_t);
    putQuaternion(out, kf.loop.relative_q);
    out << ' ' << kf.loop.relative_yaw << ' ' << kf.loop.inliers << '\n';
  }
  writeOrThrow(path, out.str());
}

std::vector<GraphKeyframe> loadPoseGraph(const std::string& path) {
  std::ifstream in(path);
  if (!in.is_open()) throw PoseGraphFileError("cannot open the pose graph file '" + path + "'");
  std::string line;
  int line_number = 0;
  auto where = [&]() { return path + " line " + std::to_string(line_number); };
  auto nextLine = [&]() {
    while (std::getline(in, line)) {
      ++line_number;
      if (!line.empty() && line[0] != '#') return true;
    }
    return false;
  };

  std::string tag, count_word;
  int version = 0;
  size_t count = 0;
  if (!nextLine() || !(std::istringstream(line) >> tag >> version) || tag != kFormatTag) {
    throw PoseGraphFileError(path + ": not a pose graph file (no '" + kFormatTag + "' header)");
  }
  if (version != kFormatVersion) {
    throw PoseGraphFileError(path + ": format version " + std::to_string(version) +
                             ", this build reads " + std::to_string(kFormatVersion));
  }
  if (!nextLine() || !(std::istringstream(line) >> count_word >> count) ||
      count_word != "keyframes") {
    throw PoseGraphFileError(where() + ": expected 'keyframes <count>'");
  }

  std::vector<GraphKeyframe> keyframes;
  keyframes.reserve(count);
  while (keyframes.size() < count) {
    if (!nextLine()) {
      throw PoseGraphFileError(path + ": ends after " + std::to_string(keyframes.size()) +
                               " of " + std::to_string(count) + " keyframes");
    }
    std::istringstream fields(line);
    GraphKeyframe kf;
    int has_loop = 0;
    double v[22];  // the non-integer fields, in file order
    fields >> kf.index >> kf.stamp_ns >> kf.sequence;
    for (int k = 0; k < 14; ++k) fields >> v[k];
    fields >> has_loop >> kf.loop.old_index;
    for (int k = 14; k < 22; ++k) fields >> v[k];
    fields >> kf.loop.inliers;
    std::string extra;
    if (fields.fail() || (fields >> extra)) {
      throw PoseGraphFileError(where() + ": expected " + std::to_string(kValuesPerLine) +
                               " numbers");
    }
    for (double value : v) {
      if (!std::isfinite(value)) throw PoseGraphFileError(where() + ": non-finite value");
    }
    if (kf.index != static_cast<int>(keyframes.size())) {
      throw PoseGraphFileError(where() + ": index " + std::to_string(kf.index) + ", expected " +
                               std::to_string(keyframes.size()));
    }
    kf.p_vio = Eigen::Vector3d(v[0], v[1], v[2]);
    kf.q_vio = quaternionOrThrow(v + 3, where());
    kf.p = Eigen::Vector3d(v[7], v[8], v[9]);
    kf.q = quaternionOrThrow(v + 10, where());
    kf.has_loop = has_loop != 0;
    kf.loop.relative_t = Eigen::Vector3d(v[14], v[15], v[16]);
    kf.loop.relative_q = quaternionOrThrow(v + 17, where());
    kf.loop.relative_yaw = v[21];
    if (kf.has_loop && (kf.loop.old_index < 0 || kf.loop.old_index >= kf.index)) {
      throw PoseGraphFileError(where() + ": loop to keyframe " +
                               std::to_string(kf.loop.old_index) + " is not to an older one");
    }
    keyframes.push_back(kf);
  }
  return keyframes;
}

}  // namespace pose_graph
