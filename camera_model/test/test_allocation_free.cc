// The feature tracker lifts ~150 points per frame: lifting and projecting must not allocate.
#include <gtest/gtest.h>
#include <vins_test/allocation_counter.h>

#include "camera_model/camera.h"
#include "camera_test_utils.h"

namespace camera_model {
namespace {

TEST(CameraModels, LiftAndProjectDoNotAllocate) {
  const std::vector<std::string> files = {
      testing_utils::eurocConfigPath(),
      testing_utils::testDataPath("kannala_brandt_512x512.yaml"),
      testing_utils::testDataPath("mei_752x480.yaml"),
      testing_utils::testDataPath("scaramuzza_1280x960.yaml")};
  for (const std::string& file : files) {
    const long at_start = vins_test::heapAllocations();
    const CameraPtr camera = loadCameraFromYaml(file);
    const auto grid = testing_utils::imageGrid(*camera, 16.0);
    const long before = vins_test::heapAllocations();
    ASSERT_GT(before - at_start, 0) << "the counting operator new is not in effect";
    double checksum = 0.0;
    for (const Eigen::Vector2d& pixel : grid) {
      Eigen::Vector3d ray;
      Eigen::Vector3d sphere;
      Eigen::Vector2d reprojected;
      Eigen::Matrix<double, 2, 3> J;
      camera->liftProjective(pixel, ray);
      camera->liftSphere(pixel, sphere);
      camera->spaceToPlane(ray, reprojected, J);
      camera->undistToPlane(Eigen::Vector2d(0.1, 0.2), reprojected);
      checksum += reprojected.x() + J(0, 0) + sphere.z();
    }
    const long allocations = vins_test::heapAllocations() - before;
    std::printf("  figure: %s heap allocations in %zu lift/project calls = %ld (threshold 0)\n",
                modelTypeToString(camera->modelType()).c_str(), 4 * grid.size(), allocations);
    EXPECT_EQ(allocations, 0);
    EXPECT_TRUE(std::isfinite(checksum));
  }
}

}  // namespace
}  // namespace camera_model
