#include "synthetic_scene.h"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace feature_tracker {
namespace testing {
namespace {

int mirrorIndex(long i, int n) {
  const long period = 2L * n;
  long m = i % period;
  if (m < 0) m += period;
  return static_cast<int>(m < n ? m : period - 1 - m);
}

}  // namespace

double sampleMirrored(const cv::Mat& texture, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const double ax = x - fx, ay = y - fy;
  const int x0 = mirrorIndex(static_cast<long>(fx), texture.cols);
  const int x1 = mirrorIndex(static_cast<long>(fx) + 1, texture.cols);
  const int y0 = mirrorIndex(static_cast<long>(fy), texture.rows);
  const int y1 = mirrorIndex(static_cast<long>(fy) + 1, texture.rows);
  const float* r0 = texture.ptr<float>(y0);
  const float* r1 = texture.ptr<float>(y1);
  return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x1]);
}

SyntheticScene::SyntheticScene(camera_model::CameraConstPtr camera) : camera_(std::move(camera)) {
  if (!camera_) throw std::invalid_argument("SyntheticScene: no camera");
  const int w = camera_->imageWidth(), h = camera_->imageHeight();
  pixel_rays_.resize(static_cast<size_t>(w) * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      camera_->liftProjective(Eigen::Vector2d(u, v), pixel_rays_[static_cast<size_t>(v) * w + u]);
    }
  }
}

int SyntheticScene::addPlane(const TexturedPlane& plane) {
  if (plane.texture.type() != CV_32F || plane.texture.empty()) {
    throw std::invalid_argument("SyntheticScene: texture must be CV_32F");
  }
  planes_.push_back(plane);
  return static_cast<int>(planes_.size()) - 1;
}

bool SyntheticScene::castRay(const CameraPose& pose, int frame, const Eigen::Vector3d& ray_cam,
                             SurfaceHit& hit, double& intensity, bool want_intensity) const {
  const Eigen::Vector3d dir = pose.R_wc * ray_cam;
  double best_s = std::numeric_limits<double>::infinity();
  double best_a = 0.0, best_b = 0.0;
  for (size_t i = 0; i < planes_.size(); ++i) {
    const TexturedPlane& p = planes_[i];
    const Eigen::Vector3d origin = p.origin + frame * p.velocity_per_frame;
    const Eigen::Vector3d normal = p.axis_u.cross(p.axis_v);
    const double denom = normal.dot(dir);
    if (std::abs(denom) < 1e-12) continue;
    const double s = normal.dot(origin - pose.t_wc) / denom;
    if (!(s > 1e-6) || s >= best_s) continue;
    const Eigen::Vector3d offset = pose.t_wc + s * dir - origin;
    const double a = offset.dot(p.axis_u), b = offset.dot(p.axis_v);
    if (std::abs(a) > p.half_u || std::abs(b) > p.half_v) continue;
    best_s = s;
    best_a = a;
    best_b = b;
    hit.plane = static_cast<int>(i);
  }
  if (!std::isfinite(best_s)) return false;
  hit.point = pose.t_wc + best_s * dir;
  if (want_intensity) {
    const TexturedPlane& p = planes_[hit.plane];
    intensity = sampleMirrored(p.texture, best_a * p.texels_per_metre + p.texture.cols / 2.0,
                               best_b * p.texels_per_metre + p.texture.rows / 2.0);
  }
  return true;
}

cv::Mat SyntheticScene::render(const CameraPose& pose, int frame, double noise_sigma) const {
  const int w = camera_->imageWidth(), h = camera_->imageHeight();
  cv::Mat image(h, w, CV_32F);
  for (int v = 0; v < h; ++v) {
    float* row = image.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      SurfaceHit hit;
      double intensity = 0.0;
      row[u] = castRay(pose, frame, pixel_rays_[static_cast<size_t>(v) * w + u], hit, intensity,
                       true)
                   ? static_cast<float>(intensity)
                   : 0.0f;
    }
  }
  if (noise_sigma > 0.0) {
    cv::Mat noise(image.size(), CV_32F);
    cv::RNG rng(1000 + frame);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
    image += noise;
  }
  cv::Mat out;
  image.convertTo(out, CV_8U);  // saturating
  return out;
}

bool SyntheticScene::castPixel(const CameraPose& pose, int frame, const Eigen::Vector2d& pixel,
                               SurfaceHit& hit) const {
  Eigen::Vector3d ray;
  camera_->liftProjective(pixel, ray);
  double unused = 0.0;
  return castRay(pose, frame, ray, hit, unused, false);
}

bool SyntheticScene::project(const CameraPose& pose, const Eigen::Vector3d& point,
                             Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d in_camera = pose.R_wc.transpose() * (point - pose.t_wc);
  if (in_camera.z() <= 1e-6) return false;
  camera_->spaceToPlane(in_camera, pixel);
  return true;
}

bool SyntheticScene::isVisible(const CameraPose& pose, int frame, const Eigen::Vector3d& point,
                               int plane, Eigen::Vector2d& pixel) const {
  if (!project(pose, point, pixel)) return false;
  if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() > camera_->imageWidth() - 1 ||
      pixel.y() > camera_->imageHeight() - 1) {
    return false;
  }
  SurfaceHit hit;
  return castPixel(pose, frame, pixel, hit) && hit.plane == plane &&
         (hit.point - point).norm() < 1e-3 * (1.0 + (point - pose.t_wc).norm());
}

}  // namespace testing
}  // namespace feature_tracker
