// What one nonlinear solve of the sliding window did, whichever solver ran it. The solvers
// return it (SchurDoglegSummary adds its own step counts), WindowOptimizer's SolveSummary adds
// timing and the covariance, and each frame's FrameReport carries it.
#pragma once

#include <string>

namespace vins_estimator {

struct SolveOutcome {
  bool usable = false;        // the blocks hold a state no worse than the initial one
  int iterations = 0;         // steps tried (0: no solve)
  double initial_cost = 0.0;  // 1/2 sum of rho(|r|^2), as Ceres
  double final_cost = 0.0;
  std::string message;        // the solver's termination message
  // Set when the solver could not do its job: its linear solver failed (no step could be
  // computed) or the result is unusable. Empty for a normal solve, whatever its termination.
  std::string failure;
};

}  // namespace vins_estimator
