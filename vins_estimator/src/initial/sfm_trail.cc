#include "vins_estimator/initial/sfm_trail.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vins_estimator {

void SfmTrailOptions::validate() const {
  auto require = [](bool ok, const std::string& message) {
    if (!ok) throw std::invalid_argument("SfmTrailOptions: " + message);
  };
  require(std::isfinite(max_span_before_window) && max_span_before_window >= 0.0,
          "max_span_before_window must be finite and >= 0");
  require(min_shared_frames >= 3, "min_shared_frames must be >= 3");
  require(std::isfinite(max_position_misfit) && max_position_misfit > 0.0,
          "max_position_misfit must be finite and > 0");
  require(std::isfinite(max_rotation_misfit_deg) && max_rotation_misfit_deg > 0.0,
          "max_rotation_misfit_deg must be finite and > 0");
  require(std::isfinite(stamp_tolerance) && stamp_tolerance > 0.0,
          "stamp_tolerance must be finite and > 0");
}

SfmTrail::SfmTrail(const SfmTrailOptions& options) : options_(options) { options_.validate(); }

void SfmTrail::clear() {
  before_window_.clear();
  window_.clear();
  chain_note_.clear();
}

double SfmTrail::spanBeforeWindow() const {
  if (before_window_.empty() || window_.empty()) return 0.0;
  return window_.front().stamp - before_window_.front().stamp;
}

bool SfmTrail::linked(const Frame& previous, const Frame& next) const {
  return next.preintegration &&
         std::abs(next.preintegration->sumDt() - (next.stamp - previous.stamp)) <=
             options_.stamp_tolerance;
}

namespace {

// The rotation closest (Frobenius) to a sum of rotations: their chordal mean.
Eigen::Matrix3d projectToRotation(const Eigen::Matrix3d& sum) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

double angleDeg(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI;
}

}  // namespace

void SfmTrail::record(const std::vector<double>& stamps,
                      const std::vector<AlignmentFrame>& frames) {
  if (stamps.size() != frames.size()) {
    throw std::invalid_argument("SfmTrail::record: " + std::to_string(stamps.size()) +
                                " stamps for " + std::to_string(frames.size()) + " frames");
  }
  std::vector<Frame> incoming(frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    if (k > 0 && !(stamps[k] > stamps[k - 1])) {
      throw std::invalid_argument("SfmTrail::record: stamps not increasing at frame " +
                                  std::to_string(k));
    }
    if (k > 0 && !frames[k].preintegration) {
      throw std::invalid_argument("SfmTrail::record: frame " + std::to_string(k) +
                                  " has no preintegration");
    }
    incoming[k].stamp = stamps[k];
    incoming[k].R_c0_b = frames[k].R_c0_b;
    incoming[k].p_c0_c = frames[k].p_c0_c;
    if (k > 0) {
      incoming[k].preintegration = std::make_unique<ImuPreintegration>(*frames[k].preintegration);
    }
  }

  const auto restart = [&](const std::string& why) {
    before_window_.clear();
    window_ = std::move(incoming);
    chain_note_ = why;
  };
  if (incoming.empty() || window_.empty()) {
    restart("no earlier reconstruction");
    return;
  }

  // The old chain, oldest first, and where the new window starts in it.
  std::vector<Frame*> old;
  for (Frame& f : before_window_) old.push_back(&f);
  for (Frame& f : window_) old.push_back(&f);
  const auto same_stamp = [&](const Frame* f, double stamp) {
    return std::abs(f->stamp - stamp) <= options_.stamp_tolerance;
  };
  const auto start = std::find_if(old.begin(), old.end(), [&](const Frame* f) {
    return same_stamp(f, incoming.front().stamp);
  });
  if (start == old.end()) {
    restart("the window's first frame was not in the last reconstruction");
    return;
  }
  const size_t junction = static_cast<size_t>(start - old.begin());

  // Frames both reconstructions hold.
  std::vector<std::pair<const Frame*, const Frame*>> shared;  // (old, new)
  for (const Frame& f : incoming) {
    for (size_t i = junction; i < old.size(); ++i) {
      if (same_stamp(old[i], f.stamp)) shared.emplace_back(old[i], &f);
    }
  }
  if (static_cast<int>(shared.size()) < options_.min_shared_frames) {
    restart(std::to_string(shared.size()) + " frames shared with the last reconstruction");
    return;
  }

  // Similarity old SfM frame -> new: rotation from the orientations (camera positions over a
  // second of flight can be nearly collinear), then scale and translation from the positions.
  Eigen::Matrix3d rotation_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d old_mean = Eigen::Vector3d::Zero(), new_mean = Eigen::Vector3d::Zero();
  for (const auto& [o, n] : shared) {
    rotation_sum += n->R_c0_b * o->R_c0_b.transpose();
    old_mean += o->p_c0_c;
    new_mean += n->p_c0_c;
  }
  old_mean /= static_cast<double>(shared.size());
  new_mean /= static_cast<double>(shared.size());
  const Eigen::Matrix3d R = projectToRotation(rotation_sum);
  double rotation_misfit_deg = 0.0, dot = 0.0, old_spread = 0.0, new_spread = 0.0;
  for (const auto& [o, n] : shared) {
    rotation_misfit_deg =
        std::max(rotation_misfit_deg, angleDeg(n->R_c0_b * (R * o->R_c0_b).transpose()));
    dot += (R * (o->p_c0_c - old_mean)).dot(n->p_c0_c - new_mean);
    old_spread += (o->p_c0_c - old_mean).squaredNorm();
    new_spread += (n->p_c0_c - new_mean).squaredNorm();
  }
  const double scale = old_spread > 0.0 ? dot / old_spread : 0.0;
  const Eigen::Vector3d translation = new_mean - scale * R * old_mean;
  double misfit2 = 0.0;
  for (const auto& [o, n] : shared) {
    misfit2 += (scale * R * o->p_c0_c + translation - n->p_c0_c).squaredNorm();
  }
  const double position_misfit = new_spread > 0.0 ? std::sqrt(misfit2 / new_spread) : INFINITY;
  if (!(scale > 0.0) || !(position_misfit <= options_.max_position_misfit) ||
      !(rotation_misfit_deg <= options_.max_rotation_misfit_deg)) {
    restart("the last reconstruction does not fit this one: positions " +
            std::to_string(100.0 * position_misfit) + " % of their spread, orientations up to " +
            std::to_string(rotation_misfit_deg) + " deg");
    return;
  }

  // The new window's first frame keeps the preintegration that linked it to the old chain.
  if (junction > 0) {
    Frame& first = incoming.front();
    if (old[junction]->preintegration) {
      first.preintegration = std::make_unique<ImuPreintegration>(*old[junction]->preintegration);
    }
    if (!linked(*old[junction - 1], first)) {
      restart("the IMU does not link the window to the last reconstruction");
      return;
    }
  }

  std::vector<Frame> before;
  for (size_t i = 0; i < junction; ++i) {
    Frame moved;
    moved.stamp = old[i]->stamp;
    moved.R_c0_b = R * old[i]->R_c0_b;
    moved.p_c0_c = scale * R * old[i]->p_c0_c + translation;
    moved.preintegration = std::move(old[i]->preintegration);
    before.push_back(std::move(moved));
  }
  const double first_stamp = incoming.front().stamp;
  const auto kept = std::find_if(before.begin(), before.end(), [&](const Frame& f) {
    return first_stamp - f.stamp <= options_.max_span_before_window + options_.stamp_tolerance;
  });
  before.erase(before.begin(), kept);
  if (!before.empty()) before.front().preintegration.reset();  // links to a dropped frame
  else incoming.front().preintegration.reset();
  before_window_ = std::move(before);
  window_ = std::move(incoming);
  chain_note_.clear();
}

std::vector<AlignmentFrame> SfmTrail::chain(
    std::vector<std::unique_ptr<ImuPreintegration>>* storage) const {
  std::vector<AlignmentFrame> frames;
  if (before_window_.empty()) return frames;
  storage->clear();
  const auto append = [&](const Frame& f) {
    AlignmentFrame a;
    a.R_c0_b = f.R_c0_b;
    a.p_c0_c = f.p_c0_c;
    if (f.preintegration) {
      storage->push_back(std::make_unique<ImuPreintegration>(*f.preintegration));
      a.preintegration = storage->back().get();
    }
    frames.push_back(a);
  };
  for (const Frame& f : before_window_) append(f);
  for (const Frame& f : window_) append(f);
  return frames;
}

}  // namespace vins_estimator
