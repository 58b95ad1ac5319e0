// The filter's output as the controller sees it in a closed-loop run.
//
// The frames' side of a run (the filter) may run on a thread of its own,
// behind the physics.  It publishes, after each physics step it has
// consumed, the filter's odometry and health at that step.  The controller
// at step k reads the snapshot of step k − d, d = estimator.latency_s in
// physics steps: the filter's processing latency, modelled in sim time so
// that a seed gives the same flight whatever the threads.  Reading waits
// until the consumer has got that far.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "models/messages.h"

namespace murk {

class EstimateFeed {
 public:
  /// The consumer: `step` (0, 1, …, in order) has been consumed, with the
  /// filter's new snapshot, or none when the step did not change the filter
  /// (a step without an IMU sample): the last one stands.
  void Publish(std::int64_t step, std::optional<EstimateSnapshot> changed) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (changed) published_.push_back({step, std::move(*changed)});
      last_step_ = step;
    }
    changed_.notify_all();
  }

  /// The consumer failed: no snapshot will come, and At() throws.
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopped_ = true;
    }
    changed_.notify_all();
  }

  /// The controller: the snapshot of `step` (the first, uninitialised one
  /// before step 0), waiting until it is published.  Steps are asked for in
  /// increasing order; older snapshots are dropped.  Throws
  /// std::runtime_error once the consumer has stopped.
  EstimateSnapshot At(std::int64_t step) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (step < 0) return {};
    changed_.wait(lock, [&] { return last_step_ >= step || stopped_; });
    if (last_step_ < step) throw std::runtime_error("the filter's side of the run stopped");
    if (published_.empty()) return {};
    while (published_.size() > 1 && published_[1].step <= step) published_.pop_front();
    return published_.front().snapshot;
  }

 private:
  struct Entry {
    std::int64_t step;
    EstimateSnapshot snapshot;
  };
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Entry> published_;
  std::int64_t last_step_{-1};
  bool stopped_{false};
};

}  // namespace murk
