// Speed of FeatureTracker::processImage (CLAHE + optical flow + F-RANSAC + mask + detection +
// undistortion, every frame published, max_cnt 150) on the real EuRoC images and on rendered
// 752x480 frames, against a straightforward OpenCV pipeline doing the same steps.
//   feature_tracker_benchmark [--threads N] [--passes P]
// Prints ms per frame (median, p95) of thread CPU time (robust to other load on the machine) and
// of wall time. Default: OpenCV limited to 1 thread, so CPU time is the whole cost of a frame.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <string>
#include <ctime>
#include <vector>

#include "euroc_images.h"
#include "feature_tracker/feature_tracker.h"
#include "synthetic_scene.h"

namespace feature_tracker {
namespace {

using Clock = std::chrono::steady_clock;

// CPU time of the calling thread (ms).
double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Times one frame: CPU and wall ms.
class FrameTimer {
 public:
  FrameTimer() : cpu_start_(threadCpuMs()), wall_start_(Clock::now()) {}
  void stop(std::vector<double>& cpu_ms, std::vector<double>& wall_ms) const {
    cpu_ms.push_back(threadCpuMs() - cpu_start_);
    wall_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - wall_start_).count());
  }

 private:
  double cpu_start_;
  Clock::time_point wall_start_;
};

struct Timing {
  double median_ms = 0.0;  // CPU
  double p95_ms = 0.0;
  double wall_median_ms = 0.0;
  double wall_p95_ms = 0.0;
  double mean_features = 0.0;
  StageTimes mean_stages;  // FeatureTracker only
};

double percentile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<size_t>(q * values.size()))];
}

Timing summarize(const std::vector<double>& cpu_ms, const std::vector<double>& wall_ms,
                 double mean_features) {
  Timing t;
  t.median_ms = percentile(cpu_ms, 0.5);
  t.p95_ms = percentile(cpu_ms, 0.95);
  t.wall_median_ms = percentile(wall_ms, 0.5);
  t.wall_p95_ms = percentile(wall_ms, 0.95);
  t.mean_features = mean_features;
  return t;
}

// The tracker over `frames` (20 Hz stamps), `passes` times with a fresh tracker each pass.
Timing timeTracker(const TrackerParams& params, const std::vector<cv::Mat>& frames, int passes) {
  std::vector<double> ms, wall_ms;
  double features = 0.0;
  int published = 0;
  StageTimes sum;
  for (int pass = 0; pass < passes; ++pass) {
    FeatureTracker tracker(params);
    for (size_t k = 0; k < frames.size(); ++k) {
      const FrameTimer timer;
      const FrameResult r = tracker.processImage(frames[k], 0.05 * k);
      timer.stop(ms, wall_ms);
      if (isPublished(r.status)) {
        features += static_cast<double>(r.features.size());
        ++published;
      }
      sum.equalize += r.times.equalize;
      sum.pyramid += r.times.pyramid;
      sum.flow += r.times.flow;
      sum.undistort += r.times.undistort;
      sum.ransac += r.times.ransac;
      sum.mask += r.times.mask;
      sum.detect += r.times.detect;
    }
  }
  Timing t = summarize(ms, wall_ms, features / std::max(1, published));
  const double n = static_cast<double>(ms.size());
  t.mean_stages = {sum.equalize / n, sum.pyramid / n, sum.flow / n, sum.undistort / n,
                   sum.ransac / n,   sum.mask / n,    sum.detect / n};
  return t;
}

// The same steps written directly with OpenCV (pyramids rebuilt by the flow call, corners from
// goodFeaturesToTrack on the whole image), as a reference for the tracker's optimizations.
Timing timePlainOpenCv(const TrackerParams& params, const std::vector<cv::Mat>& frames,
                       int passes) {
  std::vector<double> ms, wall_ms;
  double features = 0.0;
  int published = 0;
  const auto clahe = cv::createCLAHE(3.0, cv::Size(8, 8));
  const cv::Size size(params.image_width, params.image_height);
  for (int pass = 0; pass < passes; ++pass) {
    cv::Mat previous, current;
    std::vector<cv::Point2f> previous_pts, published_pts;
    std::vector<int> lengths;
    for (size_t k = 0; k < frames.size(); ++k) {
      const FrameTimer timer;
      clahe->apply(frames[k], current);
      std::vector<cv::Point2f> pts;
      if (!previous_pts.empty()) {
        std::vector<uchar> status;
        std::vector<float> err;
        cv::calcOpticalFlowPyrLK(previous, current, previous_pts, pts, status, err,
                                 cv::Size(21, 21), 3);
        std::vector<cv::Point2f> kept, kept_published;
        std::vector<int> kept_lengths;
        for (size_t i = 0; i < pts.size(); ++i) {
          if (!status[i] || pts[i].x < 1 || pts[i].y < 1 || pts[i].x >= size.width - 1 ||
              pts[i].y >= size.height - 1) {
            continue;
          }
          kept.push_back(pts[i]);
          kept_published.push_back(published_pts[i]);
          kept_lengths.push_back(lengths[i] + 1);
        }
        pts.swap(kept);
        published_pts.swap(kept_published);
        lengths.swap(kept_lengths);
        if (pts.size() >= 8) {
          std::vector<cv::Point2f> a(pts.size()), b(pts.size());
          for (size_t i = 0; i < pts.size(); ++i) {
            Eigen::Vector3d ra, rb;
            params.camera->liftProjective(Eigen::Vector2d(published_pts[i].x, published_pts[i].y),
                                          ra);
            params.camera->liftProjective(Eigen::Vector2d(pts[i].x, pts[i].y), rb);
            a[i] = cv::Point2f(460 * ra.x() / ra.z() + size.width / 2.0,
                               460 * ra.y() / ra.z() + size.height / 2.0);
            b[i] = cv::Point2f(460 * rb.x() / rb.z() + size.width / 2.0,
                               460 * rb.y() / rb.z() + size.height / 2.0);
          }
          std::vector<uchar> inliers;
          cv::findFundamentalMat(a, b, cv::FM_RANSAC, params.f_threshold, 0.99, inliers);
          std::vector<cv::Point2f> kept_pts;
          std::vector<int> kept_len;
          for (size_t i = 0; i < pts.size(); ++i) {
            if (inliers.empty() || inliers[i]) {
              kept_pts.push_back(pts[i]);
              kept_len.push_back(lengths[i]);
            }
          }
          pts.swap(kept_pts);
          lengths.swap(kept_len);
        }
      }
      cv::Mat mask(size, CV_8UC1, cv::Scalar(255));
      std::vector<size_t> order(pts.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(),
                       [&](size_t a, size_t b) { return lengths[a] > lengths[b]; });
      std::vector<cv::Point2f> spread;
      std::vector<int> spread_lengths;
      for (size_t i : order) {
        if (mask.at<uchar>(cv::Point(pts[i])) == 0) continue;
        spread.push_back(pts[i]);
        spread_lengths.push_back(lengths[i]);
        cv::circle(mask, pts[i], params.min_dist, cv::Scalar(0), cv::FILLED);
      }
      if (static_cast<int>(spread.size()) < params.max_cnt) {
        std::vector<cv::Point2f> corners;
        cv::goodFeaturesToTrack(current, corners, params.max_cnt - static_cast<int>(spread.size()),
                                0.01, params.min_dist, mask);
        for (const auto& c : corners) {
          spread.push_back(c);
          spread_lengths.push_back(1);
        }
      }
      for (const auto& p : spread) {  // undistortion of the published points
        Eigen::Vector3d ray;
        params.camera->liftProjective(Eigen::Vector2d(p.x, p.y), ray);
      }
      timer.stop(ms, wall_ms);
      if (k > 0) {
        features += static_cast<double>(spread.size());
        ++published;
      }
      previous_pts = spread;
      published_pts = spread;
      lengths = spread_lengths;
      cv::swap(previous, current);
    }
  }
  return summarize(ms, wall_ms, features / std::max(1, published));
}

std::vector<cv::Mat> renderSyntheticFrames(const TrackerParams& params,
                                           const std::vector<testing::EurocImage>& textures,
                                           int count) {
  auto texture = [&](size_t index, bool flip) {
    cv::Mat grey = cv::imread(textures[index % textures.size()].path, cv::IMREAD_GRAYSCALE);
    if (flip) cv::flip(grey, grey, -1);
    cv::Mat t;
    grey.convertTo(t, CV_32F);
    cv::GaussianBlur(t, t, cv::Size(0, 0), 0.7);
    return t;
  };
  testing::SyntheticScene scene(params.camera);
  testing::TexturedPlane wall;
  wall.origin = Eigen::Vector3d(0, 0, 6);
  wall.texture = texture(0, false);
  wall.texels_per_metre = 90;
  scene.addPlane(wall);
  testing::TexturedPlane box = wall;
  box.origin = Eigen::Vector3d(-1.25, 0, 3);
  box.half_u = 0.95;
  box.half_v = 1.5;
  box.texture = texture(60, true);
  box.texels_per_metre = 150;
  scene.addPlane(box);
  testing::TexturedPlane floor;
  floor.origin = Eigen::Vector3d(0, 1.2, 0);
  floor.axis_v = Eigen::Vector3d::UnitZ();
  floor.texture = texture(30, true);
  floor.texels_per_metre = 120;
  scene.addPlane(floor);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < count; ++k) {
    // A sideways sweep with yaw and a little forward motion: features leave and enter the view.
    const double phase = 2.0 * CV_PI * k / count;
    testing::CameraPose pose;
    pose.R_wc = (Eigen::AngleAxisd(0.2 * std::sin(phase), Eigen::Vector3d::UnitY()) *
                 Eigen::AngleAxisd(0.05 * std::sin(2 * phase), Eigen::Vector3d::UnitX()))
                    .toRotationMatrix();
    pose.t_wc = Eigen::Vector3d(0.8 * std::sin(phase), 0.1 * std::sin(2 * phase),
                                0.5 * (1 - std::cos(phase)));
    frames.push_back(scene.render(pose, k, 1.0));
  }
  return frames;
}

// Detection alone on a tracking-like mask (discs of min_dist around 140 corners, 10 wanted) and
// on an open image (first frame, 150 wanted): MaskedCornerDetector against goodFeaturesToTrack.
void reportDetection(const TrackerParams& params, const std::vector<cv::Mat>& frames) {
  MaskedCornerDetector detector({0.01, static_cast<double>(params.min_dist)});
  for (const bool masked : {true, false}) {
    std::vector<double> ours_cpu, ours_wall, opencv_cpu, opencv_wall;
    for (size_t k = 0; k < frames.size(); k += 3) {
      cv::Mat mask;
      const int wanted = masked ? 10 : params.max_cnt;
      if (masked) {
        std::vector<cv::Point2f> existing;
        cv::goodFeaturesToTrack(frames[k], existing, 140, 0.01, params.min_dist);
        mask = cv::Mat(frames[k].size(), CV_8UC1, cv::Scalar(255));
        for (const auto& p : existing) cv::circle(mask, p, params.min_dist, 0, cv::FILLED);
      }
      std::vector<cv::Point2f> corners;
      const FrameTimer ours;
      detector.detect(frames[k], mask, wanted, corners);
      ours.stop(ours_cpu, ours_wall);
      const FrameTimer opencv;
      cv::goodFeaturesToTrack(frames[k], corners, wanted, 0.01, params.min_dist, mask);
      opencv.stop(opencv_cpu, opencv_wall);
    }
    std::printf("detection %-40s CPU median: MaskedCornerDetector %5.2f ms, "
                "goodFeaturesToTrack %5.2f ms\n",
                masked ? "(tracking mask, 10 corners)" : "(open image, 150 corners)",
                percentile(ours_cpu, 0.5), percentile(opencv_cpu, 0.5));
  }
}

// CLAHE (clip 3, 8x8) alone: ClaheEqualizer against cv::CLAHE.
void reportEqualization(const std::vector<cv::Mat>& frames) {
  ClaheEqualizer ours(3.0, 8);
  const auto opencv = cv::createCLAHE(3.0, cv::Size(8, 8));
  std::vector<double> ours_cpu, ours_wall, opencv_cpu, opencv_wall;
  cv::Mat out;
  for (const cv::Mat& frame : frames) {
    const FrameTimer a;
    ours.apply(frame, out);
    a.stop(ours_cpu, ours_wall);
    const FrameTimer b;
    opencv->apply(frame, out);
    b.stop(opencv_cpu, opencv_wall);
  }
  std::printf("equalization (CLAHE 3, 8x8)                        CPU median: ClaheEqualizer "
              "%5.2f ms, cv::CLAHE %5.2f ms\n",
              percentile(ours_cpu, 0.5), percentile(opencv_cpu, 0.5));
}

void report(const char* what, const Timing& t, bool stages) {
  std::printf("%-50s CPU median %5.2f ms p95 %5.2f ms | wall median %5.2f ms p95 %5.2f ms | "
              "%.1f features/frame\n",
              what, t.median_ms, t.p95_ms, t.wall_median_ms, t.wall_p95_ms, t.mean_features);
  if (!stages) return;
  const StageTimes& s = t.mean_stages;
  std::printf("    mean wall ms per frame: CLAHE %.2f, pyramid %.2f, flow %.2f, undistort %.2f, RANSAC %.2f, "
              "mask %.2f, detect %.2f\n",
              s.equalize, s.pyramid, s.flow, s.undistort, s.ransac, s.mask, s.detect);
}

int run(int argc, char** argv) {
  int threads = 1, passes = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--passes")) passes = std::max(1, std::atoi(argv[i + 1]));
  }
  cv::setNumThreads(threads);
  const auto images = testing::listEurocImages();
  if (images.empty()) {
    std::fprintf(stderr, "no EuRoC images under %s\n", testing::eurocCam0Dir().c_str());
    return 1;
  }
  TrackerParams params =
      loadTrackerParams(std::string(VINS_REPO_DIR) + "/config/euroc/euroc_config.yaml");
  params.freq = 0.0;  // every frame published: the worst case
  params.max_cnt = 150;
  std::vector<cv::Mat> real;
  for (const auto& image : images) real.push_back(cv::imread(image.path, cv::IMREAD_GRAYSCALE));
  const std::vector<cv::Mat> synthetic = renderSyntheticFrames(params, images, 120);

  std::printf("feature_tracker_benchmark: OpenCV threads %d, %d passes, max_cnt %d, min_dist %d, "
              "every frame published\n", cv::getNumThreads(), passes, params.max_cnt,
              params.min_dist);
  report("real EuRoC V1_01 (95 x 752x480), FeatureTracker", timeTracker(params, real, passes),
         true);
  report("real EuRoC V1_01, plain OpenCV pipeline", timePlainOpenCv(params, real, passes), false);
  report("synthetic 752x480 (120 frames), FeatureTracker", timeTracker(params, synthetic, passes),
         true);
  report("synthetic 752x480, plain OpenCV pipeline", timePlainOpenCv(params, synthetic, passes),
         false);
  reportDetection(params, synthetic);
  reportEqualization(real);
  return 0;
}

}  // namespace
}  // namespace feature_tracker

int main(int argc, char** argv) { return feature_tracker::run(argc, argv); }
