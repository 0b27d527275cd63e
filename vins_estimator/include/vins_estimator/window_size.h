// Size of the sliding window, shared by the feature manager, the initialization and the estimator.
#pragma once

namespace vins_estimator {

// The window holds kWindowSize + 1 frames, indexed 0 (oldest) .. kWindowSize (newest), as the
// original's WINDOW_SIZE = 10.
constexpr int kWindowSize = 10;
constexpr int kWindowFrames = kWindowSize + 1;

}  // namespace vins_estimator
