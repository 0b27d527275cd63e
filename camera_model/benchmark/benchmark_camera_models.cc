// Timing of the per-feature camera calls (not a test): liftProjective, spaceToPlane with Jacobian.
// Usage: camera_model_benchmark_camera_models [repetitions]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "camera_model/camera.h"

namespace {

struct Timing {
  double lift_ns = 0.0;
  double project_ns = 0.0;
};

Timing timeCamera(const camera_model::Camera& camera, int repetitions) {
  std::vector<Eigen::Vector2d> pixels;
  for (int v = 0; v < camera.imageHeight(); v += 8) {
    for (int u = 0; u < camera.imageWidth(); u += 8) pixels.emplace_back(u, v);
  }
  std::vector<Eigen::Vector3d> rays(pixels.size());
  using Clock = std::chrono::steady_clock;
  const auto lift_start = Clock::now();
  for (int r = 0; r < repetitions; ++r) {
    for (size_t i = 0; i < pixels.size(); ++i) camera.liftProjective(pixels[i], rays[i]);
  }
  const auto lift_end = Clock::now();
  double checksum = 0.0;
  for (int r = 0; r < repetitions; ++r) {
    for (const Eigen::Vector3d& ray : rays) {
      Eigen::Vector2d pixel;
      Eigen::Matrix<double, 2, 3> J;
      camera.spaceToPlane(ray, pixel, J);
      checksum += pixel.x() + J(0, 0);
    }
  }
  const auto project_end = Clock::now();
  const double calls = static_cast<double>(repetitions) * pixels.size();
  Timing timing;
  timing.lift_ns = std::chrono::duration<double, std::nano>(lift_end - lift_start).count() / calls;
  timing.project_ns =
      std::chrono::duration<double, std::nano>(project_end - lift_end).count() / calls;
  if (checksum == 0.123456789) std::printf("(checksum)\n");  // keeps the loop from being elided
  return timing;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::atoi(argv[1]) : 20;
  const std::string repo = VINS_REPO_DIR;
  const std::vector<std::string> files = {
      repo + "/config/euroc/euroc_config.yaml",
      repo + "/camera_model/test/data/kannala_brandt_512x512.yaml",
      repo + "/camera_model/test/data/mei_752x480.yaml",
      repo + "/camera_model/test/data/scaramuzza_1280x960.yaml"};
  std::printf("| model | file | liftProjective (ns/call) | spaceToPlane + J (ns/call) |\n");
  std::printf("|---|---|---|---|\n");
  for (const std::string& file : files) {
    try {
      const camera_model::CameraPtr camera = camera_model::loadCameraFromYaml(file);
      const Timing timing = timeCamera(*camera, repetitions);
      std::printf("| %s | %s | %.0f | %.0f |\n",
                  camera_model::modelTypeToString(camera->modelType()).c_str(),
                  file.substr(repo.size() + 1).c_str(), timing.lift_ns, timing.project_ns);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 1;
    }
  }
  return 0;
}
