// LoopDetector::placeData / replacePlaceData: the bytes of a map's place_keyframes.bin (magic,
// version, BRIEF settings, keyframes, checksum). Bags of words are recomputed on load, so the file stays valid for any
// vocabulary trained with the same BRIEF pattern.
#include "pose_graph/place_recognition/loop_detector.h"

#include "binary_io.h"

#include <cmath>
#include <limits>

namespace pose_graph {
namespace {

constexpr char kMagic[8] = {'P', 'G', 'P', 'L', 'A', 'C', 'E', 'K'};
constexpr std::uint32_t kFormatVersion = 1;

class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace

std::string LoopDetector::placeData() const {
  using binary_io::append;
  std::string bytes(kMagic, sizeof(kMagic));
  append(bytes, kFormatVersion);
  append(bytes, static_cast<std::int32_t>(params_.brief.patch_size));
  append(bytes, static_cast<std::int32_t>(params_.brief.smoothing_kernel));
  append(bytes, params_.brief.smoothing_sigma);
  append(bytes, params_.brief.pattern_seed);
  append(bytes, static_cast<std::uint32_t>(keyframes_.size()));
  for (const PlaceKeyframe& k : keyframes_) {
    append(bytes, static_cast<std::int32_t>(k.index));
    append(bytes, k.timestamp);
    append(bytes, static_cast<std::uint32_t>(k.keypoints.size()));
    for (size_t i = 0; i < k.keypoints.size(); ++i) {
      append(bytes, k.keypoints[i].x);
      append(bytes, k.keypoints[i].y);
      append(bytes, k.keypoints_normalized[i].x());
      append(bytes, k.keypoints_normalized[i].y());
      append(bytes, k.descriptors[i].words);
    }
  }
  binary_io::appendChecksum(bytes);
  return bytes;
}

void LoopDetector::replacePlaceData(const std::string& bytes, const std::string& path) {
  if (bytes.size() < sizeof(kMagic) || bytes.compare(0, sizeof(kMagic), kMagic, sizeof(kMagic)) != 0) {
    throw std::runtime_error(path + ": not a place keyframe store (bad magic header)");
  }
  if (!binary_io::checksumMatches(bytes)) {
    throw std::runtime_error(path + ": keyframe store is corrupt (checksum mismatch)");
  }
  binary_io::Reader<StoreError> reader(bytes, path);
  reader.read<std::array<char, 8>>();
  const auto version = reader.read<std::uint32_t>();
  if (version != kFormatVersion) {
    throw std::runtime_error(path + ": keyframe store version " + std::to_string(version) +
                             ", this build reads version " + std::to_string(kFormatVersion));
  }
  const auto patch_size = reader.read<std::int32_t>();
  const auto smoothing_kernel = reader.read<std::int32_t>();
  const auto smoothing_sigma = reader.read<double>();
  const auto pattern_seed = reader.read<std::uint32_t>();
  if (patch_size != params_.brief.patch_size || smoothing_kernel != params_.brief.smoothing_kernel ||
      smoothing_sigma != params_.brief.smoothing_sigma || pattern_seed != params_.brief.pattern_seed) {
    throw std::runtime_error(path + ": keyframes were described with other BRIEF settings");
  }
  const auto count = reader.read<std::uint32_t>();
  std::vector<PlaceKeyframe> loaded(count);
  for (PlaceKeyframe& k : loaded) {
    k.index = reader.read<std::int32_t>();
    k.timestamp = reader.read<double>();
    const auto corners = reader.read<std::uint32_t>();
    if (corners > bytes.size()) throw std::runtime_error(path + ": bad corner count");
    for (std::uint32_t i = 0; i < corners; ++i) {
      const float u = reader.read<float>();
      const float v = reader.read<float>();
      const double x = reader.read<double>();
      const double y = reader.read<double>();
      k.keypoints.emplace_back(u, v);
      k.keypoints_normalized.emplace_back(x, y);
      BriefDescriptor d;
      d.words = reader.read<std::array<std::uint64_t, 4>>();
      k.descriptors.push_back(d);
    }
    k.bow = vocabulary_->transform(k.descriptors);
  }
  if (reader.offset() + sizeof(std::uint64_t) != bytes.size()) {
    throw std::runtime_error(path + ": keyframe store has trailing bytes");
  }
  // Check all indices first so that a bad store leaves the detector unchanged.
  int previous = std::numeric_limits<int>::min();
  for (const PlaceKeyframe& k : loaded) {
    if (k.index <= previous) {
      throw std::runtime_error(path + ": keyframe index " + std::to_string(k.index) + " after " +
                               std::to_string(previous) + " (indices must increase)");
    }
    previous = k.index;
  }
  clear();
  for (PlaceKeyframe& k : loaded) append(std::move(k));
}

void LoopDetector::keepKeyframesBefore(int keyframe_index) {
  std::vector<PlaceKeyframe> kept = std::move(keyframes_);
  clear();
  for (PlaceKeyframe& k : kept) {
    if (k.index < keyframe_index) append(std::move(k));
  }
}

void LoopDetector::clear() {
  keyframes_.clear();
  position_of_index_.clear();
  database_ = BowDatabase(database_.wordCount());
}

}  // namespace pose_graph
