// A LoopSource for tests: returns the loops it is given for the keyframes it sees; its place
// data is the list of indices seen.
#pragma once

#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pose_graph/loop_closure.h"

namespace pose_graph {
namespace testing {

// Returns the true loop for the keyframes it was told about; records what it saw.
class FakeLoopSource : public LoopSource {
 public:
  std::map<int, LoopConstraint> loops;  // by the index the graph gives the keyframe
  std::vector<int> seen;
  std::string vocabulary = "fake_vocabulary 1 0";

  std::optional<LoopConstraint> addKeyframe(int index, const KeyframeInput&, bool detect) override {
    seen.push_back(index);
    const auto it = loops.find(index);
    if (!detect || it == loops.end()) return std::nullopt;
    return it->second;
  }
  void setExtrinsic(const Eigen::Matrix3d&, const Eigen::Vector3d&) override {}
  cv::Mat keyframeImage(int) const override { return cv::Mat(); }
  std::string vocabularyIdentity() const override { return vocabulary; }
  // Place data: the indices seen, space separated.
  std::string placeData() const override {
    std::string bytes;
    for (int index : seen) bytes += std::to_string(index) + ' ';
    return bytes;
  }
  void replacePlaceData(const std::string& bytes, const std::string& path) override {
    std::istringstream in(bytes);
    std::vector<int> loaded;
    for (int index; in >> index;) loaded.push_back(index);
    if (!in.eof()) throw std::runtime_error(path + ": not fake place data");
    seen = loaded;
  }
  void keepKeyframesBefore(int index) override {
    while (!seen.empty() && seen.back() >= index) seen.pop_back();
  }
};

}  // namespace testing
}  // namespace pose_graph
