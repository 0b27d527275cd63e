// Runs PoseGraph::optimize() on its own thread (the original's optimization thread), so the
// caller (the node's keyframe processing) never waits for a solve.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "pose_graph/pose_graph.h"

namespace pose_graph {

class BackgroundOptimizer {
 public:
  // `on_optimized` runs on the optimizer thread after every solve (e.g. publish, write the CSV).
  using Callback = std::function<void(const OptimizationReport&)>;
  BackgroundOptimizer(PoseGraph* graph, Callback on_optimized);
  ~BackgroundOptimizer();  // finishes a running solve, then stops
  BackgroundOptimizer(const BackgroundOptimizer&) = delete;
  BackgroundOptimizer& operator=(const BackgroundOptimizer&) = delete;

  // Wakes the thread; requests that arrive during a solve are merged into one more solve.
  void requestOptimization();
  // Blocks until no request is pending or running (tests, shutdown).
  void waitUntilIdle();

 private:
  void run();

  PoseGraph* graph_;
  Callback on_optimized_;
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  bool requested_ = false;
  bool running_ = false;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace pose_graph
