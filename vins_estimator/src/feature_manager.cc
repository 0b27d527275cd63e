#include "vins_estimator/feature_manager.h"

#include "vins_estimator/triangulation.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

namespace vins_estimator {

namespace {

void requireFrameIndex(int frame, int min_frame, const char* what) {
  if (frame < min_frame || frame > kWindowSize) {
    throw std::invalid_argument(std::string("FeatureManager::") + what + ": frame index " +
                                std::to_string(frame) + " outside " + std::to_string(min_frame) +
                                ".." + std::to_string(kWindowSize));
  }
}

bool isUsableMeasurement(const FeaturePoint& m) {
  return m.normalized.allFinite() && m.pixel.allFinite() && m.velocity.allFinite() &&
         m.normalized.z() > 0.0;
}

}  // namespace

std::vector<CameraPose> cameraPosesFromBody(const std::vector<Eigen::Matrix3d>& R_wb,
                                            const std::vector<Eigen::Vector3d>& p_wb,
                                            const Eigen::Matrix3d& R_bc,
                                            const Eigen::Vector3d& t_bc) {
  if (R_wb.size() != p_wb.size()) {
    throw std::invalid_argument("cameraPosesFromBody: " + std::to_string(R_wb.size()) +
                                " rotations but " + std::to_string(p_wb.size()) + " positions");
  }
  std::vector<CameraPose> cameras;
  cameras.reserve(R_wb.size());
  for (size_t k = 0; k < R_wb.size(); ++k) {
    cameras.push_back(CameraPose::fromBody(R_wb[k], p_wb[k], R_bc, t_bc));
  }
  return cameras;
}

void FeatureManagerOptions::validate() const {
  auto require = [](bool ok, const std::string& message) {
    if (!ok) throw std::invalid_argument("FeatureManagerOptions: " + message);
  };
  require(std::isfinite(min_parallax) && min_parallax > 0.0,
          "min_parallax must be finite and > 0, got " + std::to_string(min_parallax));
  require(min_tracked_features >= 0,
          "min_tracked_features must be >= 0, got " + std::to_string(min_tracked_features));
  require(std::isfinite(min_depth) && min_depth > 0.0,
          "min_depth must be finite and > 0, got " + std::to_string(min_depth));
  require(std::isfinite(initial_depth) && initial_depth > min_depth,
          "initial_depth must be finite and > min_depth, got " + std::to_string(initial_depth));
}

FeatureManager::FeatureManager(const FeatureManagerOptions& options) : options_(options) {
  options_.validate();
}

bool FeatureManager::addFeaturesCheckParallax(
    int frame_index, const std::vector<FeaturePoint>& points, double td,
    const std::optional<Eigen::Quaterniond>& gyro_rotation) {
  requireFrameIndex(frame_index, 0, "addFeaturesCheckParallax");
  last_tracked_count_ = 0;
  skipped_measurement_count_ = 0;
  last_mean_parallax_.reset();

  points_by_id_.clear();
  for (const FeaturePoint& p : points) points_by_id_.push_back(&p);
  std::stable_sort(points_by_id_.begin(), points_by_id_.end(),
                   [](const FeaturePoint* a, const FeaturePoint* b) { return a->id < b->id; });
  for (size_t k = 0; k < points_by_id_.size(); ++k) {
    const FeaturePoint& m = *points_by_id_[k];
    const int id = m.id;
    // Of a repeated id only the last point counts (stable sort: the last one comes last).
    if (k + 1 < points_by_id_.size() && points_by_id_[k + 1]->id == id) continue;
    if (!isUsableMeasurement(m)) {
      ++skipped_measurement_count_;
      continue;
    }
    FeatureObservation observation{m, td, std::nullopt};  // the measurement without its id
    observation.normalized /= m.normalized.z();
    if (options_.lens != nullptr) {
      observation.lens_jacobian = options_.lens->unitRayJacobian(observation.normalized);
    }
    const auto found = index_.find(id);
    if (found == index_.end()) {
      FeatureTrack track;
      track.id = id;
      track.start_frame = frame_index;
      track.observations.push_back(observation);
      tracks_.push_back(std::move(track));
      index_[id] = std::prev(tracks_.end());
      continue;
    }
    FeatureTrack& track = *found->second;
    if (track.endFrame() != frame_index - 1) {  // a gap or a repeated frame: cannot append
      ++skipped_measurement_count_;
      continue;
    }
    track.observations.push_back(observation);
    ++last_tracked_count_;
  }

  if (frame_index < 2 || last_tracked_count_ < options_.min_tracked_features) return true;

  std::optional<Eigen::Matrix3d> R_cam_older_newer;
  if (gyro_rotation) {
    R_cam_older_newer = R_bc_.transpose() * gyro_rotation->normalized().toRotationMatrix() * R_bc_;
  }
  double parallax_sum = 0.0;
  int parallax_count = 0;
  for (const FeatureTrack& track : tracks_) {
    if (!track.observedIn(frame_index - 2) || !track.observedIn(frame_index - 1)) continue;
    const double parallax = parallaxOf(track, frame_index, R_cam_older_newer);
    if (!std::isfinite(parallax)) continue;
    parallax_sum += parallax;
    ++parallax_count;
  }
  if (parallax_count == 0) return true;
  last_mean_parallax_ = parallax_sum / parallax_count;
  return *last_mean_parallax_ >= options_.min_parallax;
}

double FeatureManager::parallaxOf(const FeatureTrack& track, int frame_index,
                                  const std::optional<Eigen::Matrix3d>& R_cam_older_newer) const {
  const Eigen::Vector3d& older = track.observationIn(frame_index - 2).normalized;
  Eigen::Vector3d newer = track.observationIn(frame_index - 1).normalized;
  if (R_cam_older_newer) {
    newer = *R_cam_older_newer * newer;
    // Rotated behind the older camera: no meaningful image displacement to compare.
    if (newer.z() < 1e-6) return std::numeric_limits<double>::quiet_NaN();
    newer /= newer.z();
  }
  return (older.head<2>() - newer.head<2>()).norm();
}

std::vector<FeatureManager::PointPair> FeatureManager::getCorresponding(int frame_l,
                                                                        int frame_r) const {
  std::vector<PointPair> pairs;
  for (const FeatureTrack& track : tracks_) {
    if (track.observedIn(frame_l) && track.observedIn(frame_r)) {
      pairs.emplace_back(track.observationIn(frame_l).normalized,
                         track.observationIn(frame_r).normalized);
    }
  }
  return pairs;
}

bool FeatureManager::isOptimizable(const FeatureTrack& track) {
  return track.observations.size() >= 2 && track.start_frame < kWindowSize - 2;
}

int FeatureManager::optimizableFeatureCount() const {
  int count = 0;
  for (const FeatureTrack& track : tracks_) count += isOptimizable(track) ? 1 : 0;
  return count;
}

namespace {
// Largest angle at `point` (first camera's frame) between the first camera centre and another.
double parallaxAngle(const std::vector<TriangulationView>& views, const Eigen::Vector3d& point) {
  double largest = 0.0;
  for (size_t k = 1; k < views.size(); ++k) {
    const Eigen::Vector3d centre = -views[k].R_cw.transpose() * views[k].t_cw;
    const Eigen::Vector3d to_other = point - centre;
    const double cosine = point.dot(to_other) / (point.norm() * to_other.norm());
    largest = std::max(largest, std::acos(std::clamp(cosine, -1.0, 1.0)));
  }
  return largest;
}
}  // namespace

void FeatureManager::triangulate(const std::vector<CameraPose>& cameras,
                                 double min_parallax_angle) {
  for (FeatureTrack& track : tracks_) {
    if (!isOptimizable(track) || track.depth_status != DepthStatus::kUnknown) continue;
    if (track.endFrame() >= static_cast<int>(cameras.size())) {
      throw std::invalid_argument("FeatureManager::triangulate: feature " +
                                  std::to_string(track.id) + " is seen in frame " +
                                  std::to_string(track.endFrame()) + " but only " +
                                  std::to_string(cameras.size()) + " camera poses were given");
    }
    // Views relative to the first observing camera, so the solution's z is the depth.
    const CameraPose& first = cameras[track.start_frame];
    std::vector<TriangulationView> views;
    views.reserve(track.observations.size());
    for (size_t k = 0; k < track.observations.size(); ++k) {
      const CameraPose& camera = cameras[track.start_frame + k];
      TriangulationView view;
      view.R_cw = camera.R_wc.transpose() * first.R_wc;
      view.t_cw = camera.R_wc.transpose() * (first.p_wc - camera.p_wc);
      view.ray = track.observations[k].normalized;
      views.push_back(view);
    }
    const std::optional<Eigen::Vector3d> point = triangulateDlt(views);
    const bool usable = point && point->z() >= options_.min_depth;
    if (min_parallax_angle > 0.0 && !(usable && parallaxAngle(views, *point) >= min_parallax_angle)) {
      continue;
    }
    track.depth = usable ? point->z() : options_.initial_depth;
    track.depth_status = DepthStatus::kOk;
  }
}

Eigen::VectorXd FeatureManager::inverseDepths() const {
  Eigen::VectorXd inverse_depths(optimizableFeatureCount());
  int i = 0;
  for (const FeatureTrack& track : tracks_) {
    if (!isOptimizable(track)) continue;
    const bool known = track.depth_status != DepthStatus::kUnknown && track.depth > 0.0;
    inverse_depths(i++) = 1.0 / (known ? track.depth : options_.initial_depth);
  }
  return inverse_depths;
}

void FeatureManager::setInverseDepths(const Eigen::VectorXd& inverse_depths) {
  const int expected = optimizableFeatureCount();
  if (inverse_depths.size() != expected) {
    throw std::invalid_argument("FeatureManager::setInverseDepths: got " +
                                std::to_string(inverse_depths.size()) + " values for " +
                                std::to_string(expected) + " optimizable features");
  }
  int i = 0;
  for (FeatureTrack& track : tracks_) {
    if (!isOptimizable(track)) continue;
    const double inverse_depth = inverse_depths(i++);
    if (track.depth_status == DepthStatus::kUnknown) continue;  // was not optimized
    if (std::isfinite(inverse_depth) && inverse_depth > 0.0) {
      track.depth = 1.0 / inverse_depth;
      track.depth_status = DepthStatus::kOk;
    } else {
      track.depth = inverse_depth != 0.0 ? 1.0 / inverse_depth : -1.0;
      track.depth_status = DepthStatus::kFailed;
    }
  }
}

void FeatureManager::clearDepths() {
  for (FeatureTrack& track : tracks_) {
    track.depth = -1.0;
    track.depth_status = DepthStatus::kUnknown;
  }
}

void FeatureManager::scaleDepths(double factor) {
  if (!std::isfinite(factor) || factor <= 0.0) {
    throw std::invalid_argument("FeatureManager::scaleDepths: factor must be finite and > 0, got " +
                                std::to_string(factor));
  }
  for (FeatureTrack& track : tracks_) {
    if (track.depth_status != DepthStatus::kUnknown) track.depth *= factor;
  }
}

std::list<FeatureTrack>::iterator FeatureManager::eraseTrack(
    std::list<FeatureTrack>::iterator it) {
  index_.erase(it->id);
  return tracks_.erase(it);
}

void FeatureManager::removeFailures() {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    it = it->depth_status == DepthStatus::kFailed ? eraseTrack(it) : std::next(it);
  }
}

void FeatureManager::removeOutliers(const std::set<int>& feature_ids) {
  for (const int id : feature_ids) {
    const auto found = index_.find(id);
    if (found != index_.end()) eraseTrack(found->second);
  }
}

const FeatureTrack* FeatureManager::findTrack(int feature_id) const {
  const auto found = index_.find(feature_id);
  return found == index_.end() ? nullptr : &*found->second;
}

void FeatureManager::removeOldestFrame() {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (it->start_frame > 0) {
      --it->start_frame;
      ++it;
      continue;
    }
    it->observations.erase(it->observations.begin());
    // Its depth referred to the removed camera; without poses it cannot be transferred.
    it->depth = -1.0;
    it->depth_status = DepthStatus::kUnknown;
    it = it->observations.empty() ? eraseTrack(it) : std::next(it);
  }
}

void FeatureManager::removeOldestFrameShiftDepths(const CameraPose& removed_camera,
                                                  const CameraPose& new_first_camera) {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (it->start_frame > 0) {
      --it->start_frame;
      ++it;
      continue;
    }
    const Eigen::Vector3d removed_point = it->observations.front().normalized;
    it->observations.erase(it->observations.begin());
    if (it->observations.size() < 2) {
      it = eraseTrack(it);
      continue;
    }
    if (it->depth_status != DepthStatus::kUnknown) {
      // The point in the removed camera, through the world, into the new first camera (which is
      // the camera of the next observation: the track starts at frame 1 before the shift).
      const Eigen::Vector3d world =
          removed_camera.R_wc * (removed_point * it->depth) + removed_camera.p_wc;
      const Eigen::Vector3d in_new =
          new_first_camera.R_wc.transpose() * (world - new_first_camera.p_wc);
      it->depth = in_new.z() > options_.min_depth ? in_new.z() : options_.initial_depth;
    }
    ++it;
  }
}

void FeatureManager::removeSecondNewestFrame(int newest_frame) {
  requireFrameIndex(newest_frame, 1, "removeSecondNewestFrame");
  const int dropped = newest_frame - 1;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (it->start_frame > dropped) {  // starts in the newest frame, which takes the dropped index
      --it->start_frame;
      ++it;
      continue;
    }
    if (it->endFrame() < dropped) {  // ended before: unaffected
      ++it;
      continue;
    }
    it->observations.erase(it->observations.begin() + (dropped - it->start_frame));
    if (it->start_frame == dropped) {  // lost its first observation: depth referred to it
      it->depth = -1.0;
      it->depth_status = DepthStatus::kUnknown;
    }
    it = it->observations.empty() ? eraseTrack(it) : std::next(it);
  }
}

}  // namespace vins_estimator
