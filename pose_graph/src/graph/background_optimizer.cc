#include "pose_graph/background_optimizer.h"

namespace pose_graph {

BackgroundOptimizer::BackgroundOptimizer(PoseGraph* graph, Callback on_optimized)
    : graph_(graph), on_optimized_(std::move(on_optimized)) {
  thread_ = std::thread(&BackgroundOptimizer::run, this);
}

BackgroundOptimizer::~BackgroundOptimizer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void BackgroundOptimizer::requestOptimization() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    requested_ = true;
  }
  wake_.notify_all();
}

void BackgroundOptimizer::waitUntilIdle() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return (!requested_ && !running_) || stop_; });
}

void BackgroundOptimizer::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return requested_ || stop_; });
    if (stop_) break;
    requested_ = false;
    running_ = true;
    lock.unlock();
    const OptimizationReport report = graph_->optimize();
    if (report.ran && on_optimized_) on_optimized_(report);
    lock.lock();
    running_ = false;
    idle_.notify_all();
  }
  idle_.notify_all();
}

}  // namespace pose_graph
