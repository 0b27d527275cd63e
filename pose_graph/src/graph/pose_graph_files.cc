#include "pose_graph/pose_graph_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../place_recognition/binary_io.h"

namespace pose_graph {

namespace {

constexpr const char* kFormatTag = "vins_pose_graph_format";
constexpr int kFormatVersion = 2;
// index stamp_ns sequence | p_vio(3) q_vio(w x y z) | p(3) q(w x y z) |
// has_loop old_index relative_t(3) relative_q(w x y z) relative_yaw inliers
constexpr int kValuesPerLine = 3 + 7 + 7 + 2 + 7 + 2;
constexpr const char* kChecksumWord = "checksum";

std::string hex64(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016" PRIx64, value);
  return text;
}

std::string hashOf(const std::string& bytes) {
  return hex64(binary_io::fnv1a(bytes.data(), bytes.size()));
}

std::string systemError(const std::string& what) {
  return what + " (" + std::strerror(errno) + ")";
}

// Temporary file in the same folder (rename stays atomic), written, fsync'ed, renamed over
// `path`; with `durable` the folder is fsync'ed too so the rename survives a power loss.
void writeFileAtomically(const std::string& path, const std::string& bytes, bool durable) {
  const std::string temporary = path + ".tmp" + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw PoseGraphFileError(systemError("cannot open '" + temporary + "' for writing"));
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string reason = systemError("cannot write '" + temporary + "'");
      ::close(fd);
      ::unlink(temporary.c_str());
      throw PoseGraphFileError(reason);
    }
    written += static_cast<size_t>(n);
  }
  if ((durable && ::fsync(fd) != 0) || ::close(fd) != 0) {
    const std::string reason = systemError("cannot write '" + temporary + "'");
    ::unlink(temporary.c_str());
    throw PoseGraphFileError(reason);
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = systemError("cannot rename '" + temporary + "' to '" + path + "'");
    ::unlink(temporary.c_str());
    throw PoseGraphFileError(reason);
  }
  if (!durable) return;
  const std::string folder = std::filesystem::path(path).parent_path().string();
  const int folder_fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (folder_fd >= 0) {
    ::fsync(folder_fd);
    ::close(folder_fd);
  }
}

// The whole file, or PoseGraphFileError naming it.
std::string readFileOrThrow(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) {
    throw PoseGraphFileError(path + ": cannot open the " + what + " (" +
                             (std::filesystem::exists(path) ? "unreadable" : "missing") + ")");
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw PoseGraphFileError(path + ": reading the " + what + " failed");
  return bytes.str();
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

// "<word> <rest of the line>" -> rest, or PoseGraphFileError.
std::string headerValue(const std::string& line, const std::string& word, const std::string& where) {
  if (line.compare(0, word.size() + 1, word + " ") != 0 || line.size() <= word.size() + 1) {
    throw PoseGraphFileError(where + ": expected '" + word + " ...'");
  }
  return line.substr(word.size() + 1);
}

std::string graphFileText(const PoseGraphMap& map) {
  std::ostringstream out;
  out.precision(17);
  out << kFormatTag << ' ' << kFormatVersion << '\n'
      << "vocabulary " << (map.place_data.empty() ? MapIdentity::kNone : map.identity.vocabulary)
      << '\n'
      << "camera " << map.identity.camera << '\n';
  if (map.place_data.empty()) {
    out << "place_data " << MapIdentity::kNone << '\n';
  } else {
    out << "place_data " << kMapPlaceFile << ' ' << map.place_data.size() << ' '
        << hashOf(map.place_data) << '\n';
  }
  out << "# index stamp_ns sequence p_vio(x y z) q_vio(w x y z) p(x y z) q(w x y z) has_loop "
         "old_index relative_t(x y z) relative_q(w x y z) relative_yaw(rad) inliers\n"
      << "keyframes " << map.keyframes.size() << '\n';
  for (const GraphKeyframe& kf : map.keyframes) {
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
  std::string text = out.str();
  text += std::string(kChecksumWord) + ' ' + hashOf(text) + '\n';
  return text;
}

GraphKeyframe parseKeyframeLine(const std::string& line, const std::string& where) {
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
    throw PoseGraphFileError(where + ": expected " + std::to_string(kValuesPerLine) + " numbers");
  }
  for (double value : v) {
    if (!std::isfinite(value)) throw PoseGraphFileError(where + ": non-finite value");
  }
  kf.p_vio = Eigen::Vector3d(v[0], v[1], v[2]);
  kf.q_vio = quaternionOrThrow(v + 3, where);
  kf.p = Eigen::Vector3d(v[7], v[8], v[9]);
  kf.q = quaternionOrThrow(v + 10, where);
  kf.has_loop = has_loop != 0;
  kf.loop.relative_t = Eigen::Vector3d(v[14], v[15], v[16]);
  kf.loop.relative_q = quaternionOrThrow(v + 17, where);
  kf.loop.relative_yaw = v[21];
  return kf;
}

// Parses the text of pose_graph.txt; `path` for messages. The place data is not read here.
PoseGraphMap parseGraphFile(const std::string& text, const std::string& path,
                            std::string* place_size_and_hash) {
  std::istringstream in(text);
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

  std::string tag;
  int version = 0;
  if (!nextLine() || !(std::istringstream(line) >> tag >> version) || tag != kFormatTag) {
    throw PoseGraphFileError(path + ": not a pose graph map file (no '" + kFormatTag +
                             "' header)");
  }
  if (version != kFormatVersion) {
    throw PoseGraphFileError(path + ": map format version " + std::to_string(version) +
                             ", this build reads version " + std::to_string(kFormatVersion));
  }
  // The checksum line ends the file; anything cut off loses it.
  const std::string checksum_prefix = std::string("\n") + kChecksumWord + ' ';
  const size_t checksum_at = text.rfind(checksum_prefix);
  if (checksum_at == std::string::npos || text.back() != '\n') {
    throw PoseGraphFileError(path + ": the file is truncated (" + std::to_string(text.size()) +
                             " bytes, no final checksum line)");
  }
  const std::string stored = text.substr(checksum_at + checksum_prefix.size(),
                                         text.size() - 1 - checksum_at - checksum_prefix.size());
  if (stored != hashOf(text.substr(0, checksum_at + 1))) {
    throw PoseGraphFileError(path + ": the file is corrupt (checksum mismatch)");
  }

  PoseGraphMap map;
  if (!nextLine()) throw PoseGraphFileError(path + ": no vocabulary line");
  map.identity.vocabulary = headerValue(line, "vocabulary", where());
  if (!nextLine()) throw PoseGraphFileError(path + ": no camera line");
  map.identity.camera = headerValue(line, "camera", where());
  if (!nextLine()) throw PoseGraphFileError(path + ": no place_data line");
  *place_size_and_hash = headerValue(line, "place_data", where());

  std::string count_word;
  size_t count = 0;
  if (!nextLine() || !(std::istringstream(line) >> count_word >> count) ||
      count_word != "keyframes") {
    throw PoseGraphFileError(where() + ": expected 'keyframes <count>'");
  }
  map.keyframes.reserve(std::min<size_t>(count, text.size()));
  while (map.keyframes.size() < count) {
    if (!nextLine() || line.compare(0, std::strlen(kChecksumWord), kChecksumWord) == 0) {
      throw PoseGraphFileError(path + ": ends after " + std::to_string(map.keyframes.size()) +
                               " of " + std::to_string(count) + " keyframes");
    }
    GraphKeyframe kf = parseKeyframeLine(line, where());
    if (kf.index != static_cast<int>(map.keyframes.size())) {
      throw PoseGraphFileError(where() + ": index " + std::to_string(kf.index) + ", expected " +
                               std::to_string(map.keyframes.size()));
    }
    if (kf.has_loop && (kf.loop.old_index < 0 || kf.loop.old_index >= kf.index)) {
      throw PoseGraphFileError(where() + ": loop to keyframe " +
                               std::to_string(kf.loop.old_index) + " is not to an older one");
    }
    map.keyframes.push_back(kf);
  }
  if (nextLine() && line.compare(0, std::strlen(kChecksumWord), kChecksumWord) != 0) {
    throw PoseGraphFileError(where() + ": more keyframes than the " + std::to_string(count) +
                             " announced");
  }
  return map;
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
  // Rewritten after every keyframe: atomic, but not worth an fsync each time.
  writeFileAtomically(path, text, false);
}

std::string describeVocabularyFile(const std::string& path) {
  const std::string bytes = readFileOrThrow(path, "vocabulary");
  return std::filesystem::path(path).filename().string() + ' ' + std::to_string(bytes.size()) +
         ' ' + hashOf(bytes);
}

std::string describeCamera(const camera_model::Camera& camera) {
  std::ostringstream out;
  out << camera_model::modelTypeToString(camera.modelType()) << ' ' << camera.imageWidth() << ' '
      << camera.imageHeight();
  const double tan20 = std::tan(20.0 * M_PI / 180.0), tan35 = std::tan(35.0 * M_PI / 180.0);
  const double d35 = tan35 / std::sqrt(2.0);
  const Eigen::Vector3d rays[] = {{0, 0, 1},        {tan20, 0, 1},   {-tan20, 0, 1},
                                  {0, tan20, 1},    {0, -tan20, 1},  {d35, d35, 1},
                                  {-d35, d35, 1},   {d35, -d35, 1},  {-d35, -d35, 1}};
  char number[32];
  for (const Eigen::Vector3d& ray : rays) {
    Eigen::Vector2d pixel;
    camera.spaceToPlane(ray, pixel);
    for (int k = 0; k < 2; ++k) {
      // "-0.000" and "0.000" are the same pixel.
      const double value = std::abs(pixel[k]) < 5e-4 ? 0.0 : pixel[k];
      std::snprintf(number, sizeof(number), " %.3f", value);
      out << number;
    }
  }
  return out.str();
}

void saveMap(const std::string& folder, const PoseGraphMap& map) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw PoseGraphFileError("cannot create the map folder '" + folder + "' (" +
                                   ec.message() + ")");
  const std::filesystem::path base(folder);
  if (!map.place_data.empty()) {
    writeFileAtomically((base / kMapPlaceFile).string(), map.place_data, true);
  }
  writeFileAtomically((base / kMapGraphFile).string(), graphFileText(map), true);
}

PoseGraphMap loadMap(const std::string& folder) {
  const std::filesystem::path base(folder);
  const std::string graph_path = (base / kMapGraphFile).string();
  std::string place_size_and_hash;
  PoseGraphMap map =
      parseGraphFile(readFileOrThrow(graph_path, "pose graph map file"), graph_path,
                     &place_size_and_hash);
  if (place_size_and_hash == MapIdentity::kNone) return map;
  std::istringstream fields(place_size_and_hash);
  std::string name, hash;
  size_t size = 0;
  if (!(fields >> name >> size >> hash) || name != kMapPlaceFile) {
    throw PoseGraphFileError(graph_path + ": bad place_data line '" + place_size_and_hash + "'");
  }
  const std::string place_path = (base / kMapPlaceFile).string();
  map.place_data = readFileOrThrow(place_path, "map's place data");
  if (map.place_data.size() != size || hashOf(map.place_data) != hash) {
    throw PoseGraphFileError(place_path + ": not the place data " + graph_path + " was saved with (" +
                             std::to_string(map.place_data.size()) + " bytes, hash " +
                             hashOf(map.place_data) + "; expected " + std::to_string(size) +
                             " bytes, hash " + hash + ")");
  }
  return map;
}

bool sameCamera(const std::string& a, const std::string& b) {
  // Model and image size must match word for word; the probe pixels within 0.01 px, so a last-
  // digit rounding difference (another CPU's libm) does not refuse the same calibration.
  constexpr double kPixelTolerance = 0.01;
  std::istringstream in_a(a), in_b(b);
  std::string word_a, word_b;
  for (int i = 0; i < 3; ++i) {
    if (!(in_a >> word_a) || !(in_b >> word_b) || word_a != word_b) return a == b;
  }
  double u_a = 0.0, u_b = 0.0;
  while (in_a >> u_a) {
    if (!(in_b >> u_b) || !(std::abs(u_a - u_b) <= kPixelTolerance)) return false;
  }
  return in_a.eof() && !(in_b >> word_b);
}

void checkMapIdentity(const PoseGraphMap& map, const MapIdentity& session,
                      const std::string& folder) {
  const std::string graph_path = (std::filesystem::path(folder) / kMapGraphFile).string();
  if (!sameCamera(map.identity.camera, session.camera)) {
    throw PoseGraphFileError(graph_path + ": the map was built with another camera ('" +
                             map.identity.camera + "'; this session: '" + session.camera + "')");
  }
  if (session.vocabulary == MapIdentity::kNone) return;  // no loop detection: poses only
  if (map.place_data.empty()) {
    throw PoseGraphFileError(graph_path + ": the map has no place data (built with loop_closure "
                             "0), so no loop into it can be found");
  }
  if (map.identity.vocabulary != session.vocabulary) {
    throw PoseGraphFileError(graph_path + ": the map was built with another vocabulary ('" +
                             map.identity.vocabulary + "'; this session: '" +
                             session.vocabulary + "')");
  }
}

}  // namespace pose_graph
