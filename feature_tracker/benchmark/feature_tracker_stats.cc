// Track statistics of FeatureTracker over an image sequence, with the config's tracker settings:
//   feature_tracker_stats <config.yaml> <cam0 folder (data.csv + data/)> [--max-images N]
// Prints features per published frame, tracked (not new) features per frame, the mean track
// length (published frames a feature was seen in, over the features whose track ended), the
// fundamental-matrix RANSAC inlier ratio and the thread CPU time per image. Folders in the EuRoC
// ASL layout come from the simulator (without --no-asl) or support_files/scripts/bag_to_asl_images.py.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "asl_images.h"
#include "feature_tracker/feature_tracker.h"

namespace feature_tracker {
namespace {

double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

using testing::AslImage;
using testing::listAslImages;

int run(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s <config.yaml> <cam0 folder> [--max-images N]\n", argv[0]);
    return 2;
  }
  size_t max_images = static_cast<size_t>(-1);
  for (int i = 3; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--max-images") == 0) max_images = std::strtoul(argv[++i], nullptr, 10);
  }
  cv::setNumThreads(1);  // as in the node and the offline runner
  const TrackerParams params = loadTrackerParams(argv[1]);
  const std::vector<AslImage> images = listAslImages(argv[2]);
  if (images.empty()) {
    std::fprintf(stderr, "no images listed in %s/data.csv\n", argv[2]);
    return 2;
  }
  FeatureTracker tracker(params);
  std::map<int, int> seen_in;  // feature id -> published frames it was in
  size_t processed = 0, published = 0, features = 0, tracked = 0;
  long long ransac_in = 0, ransac_rejected = 0, lost_in_flow = 0;
  double cpu_ms = 0.0;
  for (const AslImage& image : images) {
    if (processed == max_images) break;
    const cv::Mat grey = cv::imread(image.path, cv::IMREAD_GRAYSCALE);
    const double start = threadCpuMs();
    const FrameResult result = tracker.processImage(grey, image.timestamp);
    cpu_ms += threadCpuMs() - start;
    ++processed;
    ransac_rejected += result.stats.rejected_by_fundamental;
    lost_in_flow += result.stats.lost_in_tracking;
    if (!isPublished(result.status)) continue;
    ++published;
    features += result.features.size();
    for (const Feature& f : result.features) {
      ++seen_in[f.id];
      if (f.track_length > 1) ++tracked;
    }
    // Features that entered RANSAC: the tracked ones kept, those the mask removed after it,
    // and the rejected ones.
    ransac_in += static_cast<long long>(
        std::count_if(result.features.begin(), result.features.end(),
                      [](const Feature& f) { return f.track_length > 1; }));
    ransac_in += result.stats.removed_by_mask + result.stats.rejected_by_fundamental;
  }
  // Over the features seen in >= 2 published frames: a single sighting is a corner that was never
  // tracked (it would count the detector's churn, not the tracks).
  double length_sum = 0.0;
  size_t tracks = 0;
  for (const auto& entry : seen_in) {
    if (entry.second < 2) continue;
    length_sum += entry.second;
    ++tracks;
  }
  const double p = static_cast<double>(std::max<size_t>(1, published));
  std::printf("images %zu, published %zu\n", processed, published);
  std::printf("features per frame %.1f, tracked per frame %.1f\n", features / p, tracked / p);
  std::printf("track length %.2f published frames (%zu tracks seen >= 2 times, %zu seen once)\n",
              length_sum / std::max<size_t>(1, tracks), tracks, seen_in.size() - tracks);
  std::printf("RANSAC inlier ratio %.4f; per published frame: %.1f lost in the flow, %.1f "
              "RANSAC outliers\n",
              ransac_in > 0 ? 1.0 - static_cast<double>(ransac_rejected) / ransac_in : 0.0,
              lost_in_flow / p, ransac_rejected / p);
  std::printf("CPU per image %.3f ms\n", cpu_ms / std::max<size_t>(1, processed));
  return 0;
}

}  // namespace
}  // namespace feature_tracker

int main(int argc, char** argv) { return feature_tracker::run(argc, argv); }
