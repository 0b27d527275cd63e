#include "vins_estimator/initial/initial_sfm.h"

#include "vins_estimator/feature_manager.h"
#include "vins_estimator/initial/sfm_reprojection_cost.h"
#include "vins_estimator/triangulation.h"

#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <ceres/sphere_manifold.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace vins_estimator {

std::vector<SfmFeature> sfmFeaturesFrom(const FeatureManager& features) {
  std::vector<SfmFeature> out;
  for (const FeatureTrack& track : features.tracks()) {
    if (track.observations.size() < 2) continue;
    SfmFeature feature;
    feature.id = track.id;
    for (size_t k = 0; k < track.observations.size(); ++k) {
      feature.observations.push_back(SfmObservation{track.start_frame + static_cast<int>(k),
                                                    track.observations[k].normalized.head<2>()});
    }
    out.push_back(std::move(feature));
  }
  return out;
}

void SfmOptions::validate() const {
  auto require = [](bool ok, const std::string& message) {
    if (!ok) throw std::invalid_argument("SfmOptions: " + message);
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  require(positive(focal_length), "focal_length must be finite and > 0");
  require(min_correspondences >= 8, "min_correspondences must be >= 8");
  require(std::isfinite(min_reference_parallax_px) && min_reference_parallax_px >= 0.0,
          "min_reference_parallax_px must be finite and >= 0");
  require(min_pnp_points >= 6, "min_pnp_points must be >= 6");
  require(positive(max_pnp_rms_px), "max_pnp_rms_px must be finite and > 0");
  require(positive(max_triangulation_error_px), "max_triangulation_error_px must be finite and > 0");
  require(std::isfinite(robust_loss_px) && robust_loss_px >= 0.0,
          "robust_loss_px must be finite and >= 0 (0 = no robust loss)");
  require(ba_max_iterations >= 1, "ba_max_iterations must be >= 1");
  require(positive(ba_max_time), "ba_max_time must be finite and > 0");
  require(positive(max_final_rms_px), "max_final_rms_px must be finite and > 0");
  require(max_outlier_ratio >= 0.0 && max_outlier_ratio <= 1.0,
          "max_outlier_ratio must be in [0, 1]");
}

namespace {

// 2-D/3-D matches and a reference -> camera guess in OpenCV's form (solvePnP wants the
// reference -> camera transform, X_c = R X_l + t).
struct OpenCvPnpInput {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  cv::Mat rvec, tvec;
};

OpenCvPnpInput toOpenCv(const std::vector<Eigen::Vector3d>& points_l,
                        const std::vector<Eigen::Vector2d>& observations,
                        const Eigen::Matrix3d& R_lc_guess, const Eigen::Vector3d& p_lc_guess) {
  OpenCvPnpInput in;
  for (size_t i = 0; i < points_l.size(); ++i) {
    in.object.emplace_back(points_l[i].x(), points_l[i].y(), points_l[i].z());
    in.image.emplace_back(observations[i].x(), observations[i].y());
  }
  const Eigen::Matrix3d R_cl_guess = R_lc_guess.transpose();
  const Eigen::Vector3d t_cl_guess = -R_cl_guess * p_lc_guess;
  cv::Mat R_cv;
  cv::eigen2cv(R_cl_guess, R_cv);
  cv::Rodrigues(R_cv, in.rvec);
  cv::eigen2cv(t_cl_guess, in.tvec);
  return in;
}

// OpenCV's rvec / tvec back to R_cl, t_cl.
void fromOpenCv(const cv::Mat& rvec, const cv::Mat& tvec, Eigen::Matrix3d* R_cl,
                Eigen::Vector3d* t_cl) {
  cv::Mat R_cv;
  cv::Rodrigues(rvec, R_cv);
  cv::cv2eigen(R_cv, *R_cl);
  cv::cv2eigen(tvec, *t_cl);
}

}  // namespace

PnpResult solvePnpFromGuess(const std::vector<Eigen::Vector3d>& points_l,
                            const std::vector<Eigen::Vector2d>& observations,
                            const Eigen::Matrix3d& R_lc_guess, const Eigen::Vector3d& p_lc_guess,
                            int min_points) {
  PnpResult result;
  if (points_l.size() != observations.size()) {
    result.reason = "PnP: " + std::to_string(points_l.size()) + " points but " +
                    std::to_string(observations.size()) + " observations";
    return result;
  }
  if (static_cast<int>(points_l.size()) < min_points) {
    result.reason = "PnP: only " + std::to_string(points_l.size()) + " triangulated points (need " +
                    std::to_string(min_points) + ")";
    return result;
  }
  OpenCvPnpInput in = toOpenCv(points_l, observations, R_lc_guess, p_lc_guess);
  bool solved = false;
  try {
    solved = cv::solvePnP(in.object, in.image, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), in.rvec,
                          in.tvec, true, cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception& e) {
    result.reason = std::string("PnP: solvePnP threw: ") + e.what();
    return result;
  }
  Eigen::Matrix3d R_cl;
  Eigen::Vector3d t_cl;
  fromOpenCv(in.rvec, in.tvec, &R_cl, &t_cl);
  if (!solved || !R_cl.allFinite() || !t_cl.allFinite()) {
    result.reason = "PnP: solvePnP did not converge";
    return result;
  }
  double squared_sum = 0.0;
  for (size_t i = 0; i < points_l.size(); ++i) {
    const Eigen::Vector3d X_c = R_cl * points_l[i] + t_cl;
    if (X_c.z() <= 0.0) {
      result.reason = "PnP: solution puts points behind the camera";
      return result;
    }
    squared_sum += (X_c.head<2>() / X_c.z() - observations[i]).squaredNorm();
  }
  result.rms = std::sqrt(squared_sum / points_l.size());
  result.R_lc = R_cl.transpose();
  result.p_lc = -R_cl.transpose() * t_cl;
  result.success = true;
  return result;
}

PnpResult solvePnpRansacFromGuess(const std::vector<Eigen::Vector3d>& points_l,
                                  const std::vector<Eigen::Vector2d>& observations,
                                  const Eigen::Matrix3d& R_lc_guess,
                                  const Eigen::Vector3d& p_lc_guess, int min_points,
                                  double inlier_threshold) {
  PnpResult result;
  if (points_l.size() != observations.size() || static_cast<int>(points_l.size()) < min_points) {
    result.reason = "RANSAC PnP: only " + std::to_string(points_l.size()) + " points";
    return result;
  }
  OpenCvPnpInput in = toOpenCv(points_l, observations, R_lc_guess, p_lc_guess);
  std::vector<int> inlier_ids;
  try {
    if (!cv::solvePnPRansac(in.object, in.image, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), in.rvec,
                            in.tvec, false, 100, inlier_threshold, 0.99, inlier_ids,
                            cv::SOLVEPNP_EPNP)) {
      result.reason = "RANSAC PnP found no pose";
      return result;
    }
  } catch (const cv::Exception& e) {
    result.reason = std::string("RANSAC PnP threw: ") + e.what();
    return result;
  }
  if (static_cast<int>(inlier_ids.size()) < min_points) {
    result.reason = "RANSAC PnP: " + std::to_string(inlier_ids.size()) + " inliers";
    return result;
  }
  Eigen::Matrix3d R_cl;
  Eigen::Vector3d t_cl;
  fromOpenCv(in.rvec, in.tvec, &R_cl, &t_cl);
  std::vector<Eigen::Vector3d> inlier_points;
  std::vector<Eigen::Vector2d> inlier_observations;
  for (int i : inlier_ids) {
    inlier_points.push_back(points_l[i]);
    inlier_observations.push_back(observations[i]);
  }
  result = solvePnpFromGuess(inlier_points, inlier_observations, R_cl.transpose(),
                             -R_cl.transpose() * t_cl, min_points);
  result.inliers = static_cast<int>(inlier_ids.size());
  return result;
}

namespace {

// The state of one reconstruction: poses known so far and points triangulated so far.
class Reconstruction {
 public:
  Reconstruction(int frame_count, const std::vector<SfmFeature>& features,
                 const SfmOptions& options)
      : options_(options),
        features_(features),
        has_pose_(frame_count, false),
        R_lc_(frame_count, Eigen::Matrix3d::Identity()),
        p_lc_(frame_count, Eigen::Vector3d::Zero()),
        points_(features.size()) {}

  int frameCount() const { return static_cast<int>(has_pose_.size()); }

  void setPose(int frame, const Eigen::Matrix3d& R_lc, const Eigen::Vector3d& p_lc) {
    has_pose_[frame] = true;
    R_lc_[frame] = R_lc;
    p_lc_[frame] = p_lc;
  }

  // Triangulates the not yet triangulated features seen in both frames.
  void triangulatePair(int frame_a, int frame_b) {
    for (size_t f = 0; f < features_.size(); ++f) {
      if (points_[f]) continue;
      const Eigen::Vector2d* a = observationIn(features_[f], frame_a);
      const Eigen::Vector2d* b = observationIn(features_[f], frame_b);
      if (a == nullptr || b == nullptr) continue;
      triangulateFrom(f, {{frame_a, *a}, {frame_b, *b}});
    }
  }

  // Triangulates every feature (only the untriangulated ones unless `redo`) from all its views
  // with known poses. A redone point that fails the checks keeps its previous position.
  void triangulateFromAllViews(bool redo) {
    for (size_t f = 0; f < features_.size(); ++f) {
      if (points_[f] && !redo) continue;
      std::vector<std::pair<int, Eigen::Vector2d>> views;
      for (const SfmObservation& o : features_[f].observations) {
        if (has_pose_[o.frame]) views.emplace_back(o.frame, o.point);
      }
      if (views.size() >= 2) triangulateFrom(f, views);
    }
  }

  // PnP of `frame` from the current points, starting at the pose of `guess_frame`.
  PnpResult solvePnp(int frame, int guess_frame) const {
    std::vector<Eigen::Vector3d> points;
    std::vector<Eigen::Vector2d> observations;
    for (size_t f = 0; f < features_.size(); ++f) {
      const Eigen::Vector2d* o = observationIn(features_[f], frame);
      if (points_[f] && o != nullptr) {
        points.push_back(*points_[f]);
        observations.push_back(*o);
      }
    }
    PnpResult pnp = solvePnpFromGuess(points, observations, R_lc_[guess_frame],
                                      p_lc_[guess_frame], options_.min_pnp_points);
    if (pnp.success && pnp.rms * options_.focal_length > options_.max_pnp_rms_px &&
        options_.pnp_ransac_fallback) {
      const PnpResult robust = solvePnpRansacFromGuess(
          points, observations, R_lc_[guess_frame], p_lc_[guess_frame], options_.min_pnp_points,
          options_.max_triangulation_error_px / options_.focal_length);
      if (robust.success && robust.rms * options_.focal_length <= options_.max_pnp_rms_px &&
          2 * robust.inliers >= static_cast<int>(points.size())) {
        return robust;
      }
    }
    if (pnp.success && pnp.rms * options_.focal_length > options_.max_pnp_rms_px) {
      pnp.success = false;
      pnp.reason = "PnP: reprojection RMS " + std::to_string(pnp.rms * options_.focal_length) +
                   " px above " + std::to_string(options_.max_pnp_rms_px) + " px";
    }
    return pnp;
  }

  // Bundle adjustment of all poses and points; fills the result's pose/point/error fields.
  bool bundleAdjust(int reference, int newest, SfmResult* result) const;

 private:
  static const Eigen::Vector2d* observationIn(const SfmFeature& feature, int frame) {
    for (const SfmObservation& o : feature.observations) {
      if (o.frame == frame) return &o.point;
    }
    return nullptr;
  }

  void triangulateFrom(size_t f, const std::vector<std::pair<int, Eigen::Vector2d>>& views) {
    std::vector<TriangulationView> dlt_views;
    for (const auto& [frame, point] : views) {
      TriangulationView view;
      view.R_cw = R_lc_[frame].transpose();
      view.t_cw = -R_lc_[frame].transpose() * p_lc_[frame];
      view.ray = point.homogeneous();
      dlt_views.push_back(view);
    }
    const std::optional<Eigen::Vector3d> X = triangulateDlt(dlt_views);
    if (!X) return;
    const double max_error = options_.max_triangulation_error_px / options_.focal_length;
    for (size_t v = 0; v < views.size(); ++v) {
      const Eigen::Vector3d X_c = dlt_views[v].R_cw * *X + dlt_views[v].t_cw;
      if (X_c.z() <= 0.0) return;
      if ((X_c.head<2>() / X_c.z() - views[v].second).norm() > max_error) return;
    }
    points_[f] = *X;
  }

  const SfmOptions& options_;
  const std::vector<SfmFeature>& features_;
  std::vector<bool> has_pose_;
  std::vector<Eigen::Matrix3d> R_lc_;
  std::vector<Eigen::Vector3d> p_lc_;
  std::vector<std::optional<Eigen::Vector3d>> points_;  // per feature index
};

bool Reconstruction::bundleAdjust(int reference, int newest, SfmResult* result) const {
  const int n = frameCount();
  std::vector<Eigen::Quaterniond> q(n);
  std::vector<Eigen::Vector3d> p(p_lc_);
  for (int k = 0; k < n; ++k) q[k] = Eigen::Quaterniond(R_lc_[k]).normalized();
  std::vector<Eigen::Vector3d> X(features_.size(), Eigen::Vector3d::Zero());

  ceres::Problem problem;
  const double loss_scale = options_.robust_loss_px / options_.focal_length;
  struct Residual {
    int frame;
    size_t feature;
    Eigen::Vector2d observed;
  };
  std::vector<Residual> residuals;
  for (size_t f = 0; f < features_.size(); ++f) {
    if (!points_[f]) continue;
    X[f] = *points_[f];
    for (const SfmObservation& o : features_[f].observations) {
      if (!has_pose_[o.frame]) continue;
      ceres::LossFunction* loss =
          loss_scale > 0.0 ? new ceres::HuberLoss(loss_scale) : nullptr;
      problem.AddResidualBlock(new SfmReprojectionCost(o.point), loss, q[o.frame].coeffs().data(),
                               p[o.frame].data(), X[f].data());
      residuals.push_back(Residual{o.frame, f, o.point});
    }
  }
  for (int k = 0; k < n; ++k) {
    if (!problem.HasParameterBlock(q[k].coeffs().data())) continue;
    problem.SetManifold(q[k].coeffs().data(), new QuaternionRightManifold());
  }
  // Gauge: the reference camera is the frame, the newest camera's distance from it the unit.
  if (problem.HasParameterBlock(q[reference].coeffs().data())) {
    problem.SetParameterBlockConstant(q[reference].coeffs().data());
    problem.SetParameterBlockConstant(p[reference].data());
  }
  if (problem.HasParameterBlock(p[newest].data())) {
    problem.SetManifold(p[newest].data(), new ceres::SphereManifold<3>());
  }

  // RMS over the observations within max_triangulation_error_px (the Huber loss already
  // discounts the rest), and how many are outside it.
  const double inlier_error = options_.max_triangulation_error_px / options_.focal_length;
  auto rms = [&](int* outliers) {
    double sum = 0.0;
    int inliers = 0;
    for (const Residual& r : residuals) {
      const Eigen::Vector3d X_c = q[r.frame].conjugate() * (X[r.feature] - p[r.frame]);
      const double error = (X_c.head<2>() / X_c.z() - r.observed).norm();
      if (X_c.z() > 0.0 && error <= inlier_error) {
        sum += error * error;
        ++inliers;
      }
    }
    *outliers = static_cast<int>(residuals.size()) - inliers;
    return inliers == 0 ? 0.0 : std::sqrt(sum / inliers) * options_.focal_length;
  };
  result->observation_count = static_cast<int>(residuals.size());
  int outliers = 0;
  result->initial_rms_px = rms(&outliers);

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.max_num_iterations = options_.ba_max_iterations;
  solver_options.max_solver_time_in_seconds = options_.ba_max_time;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result->ba_converged = summary.termination_type == ceres::CONVERGENCE;
  result->ba_iterations = static_cast<int>(summary.iterations.size()) - 1;
  if (!summary.IsSolutionUsable()) {
    result->reason = "bundle adjustment failed: " + summary.message;
    return false;
  }
  result->final_rms_px = rms(&outliers);
  result->outlier_count = outliers;
  if (!std::isfinite(result->final_rms_px) || result->final_rms_px > options_.max_final_rms_px) {
    result->reason = "bundle adjustment left a reprojection RMS of " +
                     std::to_string(result->final_rms_px) + " px (max " +
                     std::to_string(options_.max_final_rms_px) + " px)";
    return false;
  }
  if (outliers > options_.max_outlier_ratio * residuals.size()) {
    result->reason = "bundle adjustment left " + std::to_string(outliers) + " of " +
                     std::to_string(residuals.size()) + " observations beyond " +
                     std::to_string(options_.max_triangulation_error_px) + " px";
    return false;
  }
  result->R_lc.resize(n);
  result->p_lc = p;
  for (int k = 0; k < n; ++k) result->R_lc[k] = q[k].normalized().toRotationMatrix();
  for (size_t f = 0; f < features_.size(); ++f) {
    if (points_[f]) result->points[features_[f].id] = X[f];
  }
  return true;
}

// Keeps the observations inside 0..frame_count-1 that are finite, in increasing frame order.
std::vector<SfmFeature> sanitized(int frame_count, const std::vector<SfmFeature>& features) {
  std::vector<SfmFeature> out;
  for (const SfmFeature& feature : features) {
    SfmFeature clean;
    clean.id = feature.id;
    for (const SfmObservation& o : feature.observations) {
      const bool in_range = o.frame >= 0 && o.frame < frame_count;
      const bool increasing =
          clean.observations.empty() || o.frame > clean.observations.back().frame;
      if (in_range && increasing && o.point.allFinite()) clean.observations.push_back(o);
    }
    if (clean.observations.size() >= 2) out.push_back(std::move(clean));
  }
  return out;
}

}  // namespace

InitialSfM::InitialSfM(const SfmOptions& options) : options_(options) { options_.validate(); }

SfmResult InitialSfM::reconstruct(int frame_count, const std::vector<SfmFeature>& input) const {
  SfmResult result;
  if (frame_count < 3) {
    result.reason = "need at least 3 frames, got " + std::to_string(frame_count);
    return result;
  }
  const std::vector<SfmFeature> features = sanitized(frame_count, input);
  const int newest = frame_count - 1;

  // 1. Reference frame and its relative pose to the newest frame.
  int reference = -1;
  RelativePoseResult relative;
  std::ostringstream rejected;
  for (int l = 0; l < newest && reference < 0; ++l) {
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pairs;
    double parallax_sum = 0.0;
    for (const SfmFeature& f : features) {
      const SfmObservation *a = nullptr, *b = nullptr;
      for (const SfmObservation& o : f.observations) {
        if (o.frame == l) a = &o;
        if (o.frame == newest) b = &o;
      }
      if (a == nullptr || b == nullptr) continue;
      pairs.emplace_back(a->point.homogeneous(), b->point.homogeneous());
      parallax_sum += (a->point - b->point).norm();
    }
    const double parallax_px =
        pairs.empty() ? 0.0 : parallax_sum / pairs.size() * options_.focal_length;
    if (static_cast<int>(pairs.size()) < options_.min_correspondences ||
        parallax_px < options_.min_reference_parallax_px) {
      rejected << " frame " << l << ": " << pairs.size() << " correspondences, parallax "
               << parallax_px << " px;";
      continue;
    }
    relative = estimateRelativePose(pairs, options_.relative_pose);
    if (relative.success) {
      reference = l;
    } else {
      rejected << " frame " << l << ": " << relative.reason << ";";
    }
  }
  if (reference < 0) {
    result.reason = "no reference frame with >= " + std::to_string(options_.min_correspondences) +
                    " correspondences and " + std::to_string(options_.min_reference_parallax_px) +
                    " px parallax to the newest frame and a valid five-point pose:" +
                    rejected.str();
    return result;
  }
  result.reference_frame = reference;

  // 2. Incremental reconstruction.
  Reconstruction rec(frame_count, features, options_);
  rec.setPose(reference, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  // relative: X_newest = R X_l + t  ->  camera newest in l: R_lc = R^T, p_lc = -R^T t.
  rec.setPose(newest, relative.R.transpose(), -relative.R.transpose() * relative.t);
  rec.triangulatePair(reference, newest);
  auto pnpFailure = [&](int frame, const PnpResult& pnp) {
    result.reason = "frame " + std::to_string(frame) + ": " + pnp.reason;
    return result;
  };
  for (int i = reference + 1; i < newest; ++i) {
    const PnpResult pnp = rec.solvePnp(i, i - 1);
    if (!pnp.success) return pnpFailure(i, pnp);
    rec.setPose(i, pnp.R_lc, pnp.p_lc);
    rec.triangulatePair(i, newest);
  }
  for (int i = reference + 1; i < newest; ++i) rec.triangulatePair(reference, i);
  for (int i = reference - 1; i >= 0; --i) {
    const PnpResult pnp = rec.solvePnp(i, i + 1);
    if (!pnp.success) return pnpFailure(i, pnp);
    rec.setPose(i, pnp.R_lc, pnp.p_lc);
    rec.triangulatePair(i, reference);
  }
  // Every point again from all its views: a much better start for the adjustment than the
  // two-view points of the incremental stage.
  rec.triangulateFromAllViews(true);

  // 3. Global bundle adjustment.
  if (!rec.bundleAdjust(reference, newest, &result)) return result;
  result.success = true;
  return result;
}

}  // namespace vins_estimator
