// Which minimizer solves the sliding window (config key `window_solver`). Both run the same
// trust-region dogleg with the inverse depths eliminated by the Schur complement.
#pragma once

namespace vins_estimator {

enum class WindowSolver {
  kSchurDogleg,  // "schur_dogleg" (default): schur_dogleg_solver.h, specialized to the window
  kCeresDogleg,  // "ceres": Ceres DENSE_SCHUR + DOGLEG, the original's settings
};

}  // namespace vins_estimator
