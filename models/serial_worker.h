// Tasks run one after another, in the order they were posted: on a thread
// of the worker's own (concurrent) or at once on the caller's thread.  The
// order is the same either way, so work that depends only on the order of
// its inputs gives the same results.  Used for each camera's lane
// (sim/camera_system.cc) and for a run's frame consumer (harness/runner.cc).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <thread>

namespace murk {

class SerialWorker {
 public:
  /// `capacity`: at most this many tasks wait; Post blocks beyond it.
  explicit SerialWorker(bool concurrent, std::size_t capacity = std::numeric_limits<std::size_t>::max())
      : capacity_(capacity) {
    if (concurrent) thread_ = std::thread([this] { Work(); });
  }
  /// Runs what is queued, then joins.
  ~SerialWorker() { Stop(); }
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;

  /// Queues `task` after the ones already posted (runs it now when not
  /// concurrent).  A task that threw stops the worker: its exception is
  /// rethrown here, and no later task runs.
  void Post(std::function<void()> task) {
    if (!thread_.joinable()) {
      task();
      return;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [&] { return failure_ || queue_.size() < capacity_; });
    if (failure_) std::rethrow_exception(failure_);
    queue_.push_back(std::move(task));
    wake_.notify_all();
  }

  /// Runs every posted task, stops the thread and rethrows a task's failure.
  void Finish() {
    Stop();
    if (failure_) std::rethrow_exception(failure_);
  }

 private:
  void Work() {
    while (true) {
      std::function<void()> task;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
        if (queue_.empty()) return;  // stopped, and nothing left to do
        task = std::move(queue_.front());
        queue_.pop_front();
        wake_.notify_all();  // room for a blocked Post
      }
      try {
        task();
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        failure_ = std::current_exception();
        queue_.clear();
        wake_.notify_all();
        return;
      }
    }
  }

  void Stop() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

  const std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> queue_;
  bool stop_{false};
  std::exception_ptr failure_;
  std::thread thread_;  // last: starts after the members it uses
};

}  // namespace murk
