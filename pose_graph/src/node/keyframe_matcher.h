// Pairs each keyframe pose with the keyframe points and the image of the same stamp. The three
// topics arrive independently (images long before the estimator publishes their keyframe), so
// each side is buffered; what can no longer match is dropped and reported. Header-only, ROS-free
// (any payload type), not thread-safe.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <utility>
#include <vector>

namespace pose_graph {
namespace ros_io {

template <typename Pose, typename Points, typename Image>
class KeyframeMatcher {
 public:
  struct Match {
    int64_t stamp_ns = 0;
    Pose pose;
    Points points;
    Image image;
  };

  // `poses_only`: keyframes are complete with their pose alone (loop_closure 0: the graph needs
  // no points or images, so the node does not even subscribe to them).
  explicit KeyframeMatcher(size_t max_images = 400, bool poses_only = false)
      : max_images_(max_images), poses_only_(poses_only) {}

  void addPose(int64_t stamp_ns, Pose pose) { poses_.emplace_back(stamp_ns, std::move(pose)); }
  void addPoints(int64_t stamp_ns, Points points) {
    points_.emplace_back(stamp_ns, std::move(points));
  }
  // Keeps the newest max_images (20 s of a 20 Hz camera by default).
  void addImage(int64_t stamp_ns, Image image) {
    images_.emplace_back(stamp_ns, std::move(image));
    while (images_.size() > max_images_) images_.pop_front();
  }

  // The oldest complete keyframe, if any. Poses whose image or points are gone (a newer one is
  // already there) are dropped with a message in `problems`.
  bool next(Match* match, std::vector<std::string>* problems) {
    if (poses_only_ && !poses_.empty()) {
      match->stamp_ns = poses_.front().first;
      match->pose = std::move(poses_.front().second);
      poses_.pop_front();
      return true;
    }
    while (!poses_.empty()) {
      const int64_t stamp = poses_.front().first;
      dropOlder(&images_, stamp);
      dropOlder(&points_, stamp);
      const bool image_lost = !images_.empty() && images_.front().first > stamp;
      const bool points_lost = !points_.empty() && points_.front().first > stamp;
      if (image_lost || points_lost) {
        problems->push_back("keyframe at " + std::to_string(stamp) + " ns has no " +
                            (image_lost ? "image" : "keyframe points") + "; skipped");
        poses_.pop_front();
        continue;
      }
      if (images_.empty() || points_.empty()) return false;  // still on the way
      match->stamp_ns = stamp;
      match->pose = std::move(poses_.front().second);
      match->points = std::move(points_.front().second);
      match->image = std::move(images_.front().second);
      poses_.pop_front();
      points_.pop_front();
      images_.pop_front();
      return true;
    }
    return false;
  }

  size_t pendingPoses() const { return poses_.size(); }
  size_t bufferedImages() const { return images_.size(); }

 private:
  template <typename T>
  static void dropOlder(std::deque<std::pair<int64_t, T>>* queue, int64_t stamp) {
    while (!queue->empty() && queue->front().first < stamp) queue->pop_front();
  }

  size_t max_images_;
  bool poses_only_;
  std::deque<std::pair<int64_t, Pose>> poses_;
  std::deque<std::pair<int64_t, Points>> points_;
  std::deque<std::pair<int64_t, Image>> images_;
};

}  // namespace ros_io
}  // namespace pose_graph
