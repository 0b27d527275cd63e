// The tracker node's /diagnostics status: each image fault shows while it lasts, then clears.
#include "feature_tracker/image_stream_health.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace feature_tracker {
namespace {

FrameResult published(size_t features) {
  FrameResult r;
  r.status = FrameStatus::kPublished;
  r.features.resize(features);
  return r;
}

TEST(ImageStreamHealth, ReportsEachImageFaultWhileItLasts) {
  ImageStreamHealth health;
  EXPECT_EQ(health.report(0.0).level, ImageStreamHealth::Level::kError) << "no image yet";
  double t = 0.0;
  const auto healthy = [&](double duration) {
    for (double end = t + duration; t < end; t += 0.05) health.onImage(t, published(150));
  };
  healthy(2.0);
  EXPECT_EQ(health.report(t).level, ImageStreamHealth::Level::kOk) << health.report(t).message;

  const FrameStatus rejections[] = {FrameStatus::kRejectedEmpty, FrameStatus::kRejectedWrongSize,
                                    FrameStatus::kRejectedWrongType,
                                    FrameStatus::kRejectedRepeatedTimestamp,
                                    FrameStatus::kRejectedOutOfOrder};
  int shown = 0;
  for (FrameStatus status : rejections) {
    FrameResult bad;
    bad.status = status;
    health.onImage(t, bad);
    healthy(1.0);
    const ImageStreamHealth::Report during = health.report(t);
    std::printf("  %s\n", during.message.c_str());
    EXPECT_EQ(during.level, ImageStreamHealth::Level::kWarn);
    EXPECT_NE(during.message.find(frameStatusName(status)), std::string::npos) << during.message;
    shown += during.level == ImageStreamHealth::Level::kWarn ? 1 : 0;
    healthy(ImageStreamHealth::kRecentWindow + 0.5);
    EXPECT_EQ(health.report(t).level, ImageStreamHealth::Level::kOk) << health.report(t).message;
  }
  std::printf("  figure: rejection kinds shown = %d/%zu (threshold %zu)\n", shown,
              std::size(rejections), std::size(rejections));

  health.onInputEvent(t, "images converted from rgb8 to grey");
  FrameResult gap = published(0);
  gap.tracks_reset = true;
  health.onImage(t, gap);
  const ImageStreamHealth::Report r = health.report(t + 0.1);
  EXPECT_NE(r.message.find("rgb8"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("tracks restarted"), std::string::npos) << r.message;
  // Silence is an error.
  EXPECT_EQ(health.report(t + 2.0).level, ImageStreamHealth::Level::kError);
}

}  // namespace
}  // namespace feature_tracker
