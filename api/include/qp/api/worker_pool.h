#pragma once
// Threads shared by every /v1/batch of a process: a batch computes on its own thread plus up
// to a few helpers from here, so the threads a server starts for batches are bounded by the
// pool, not by the number of batches.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace qp::api {

class WorkerPool {
 public:
  /// At most `helpers` threads, started when first needed and joined by the destructor.
  explicit WorkerPool(unsigned helpers);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Runs `task` on the calling thread and on up to `helpers` pool threads that are free
  /// while it runs; returns once every run has returned. `task` must be safe to run on
  /// several threads at once and should end when there is no work left for it (a helper that
  /// frees up late then finds nothing to do): e.g. a loop taking indices from an atomic.
  void run(const std::function<void()>& task, unsigned helpers);

  unsigned capacity() const { return capacity_; }
  /// Threads started so far (at most capacity()).
  std::size_t started() const;

 private:
  struct Job;
  void work();

  const unsigned capacity_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::shared_ptr<Job>> jobs_;  // jobs that still take helpers
  std::vector<std::thread> threads_;
  unsigned idle_ = 0;
  bool stopping_ = false;
};

}  // namespace qp::api
