#include "qp/api/worker_pool.h"

#include <algorithm>

namespace qp::api {

// One run(): how many more helpers it takes, and how many are inside its task now.
struct WorkerPool::Job {
  const std::function<void()>* task;
  unsigned wanted;
  unsigned active = 0;
  std::condition_variable done;
};

WorkerPool::WorkerPool(unsigned helpers) : capacity_(helpers) {}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

std::size_t WorkerPool::started() const {
  std::lock_guard lock(mutex_);
  return threads_.size();
}

void WorkerPool::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    ++idle_;
    wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
    --idle_;
    if (stopping_) return;
    std::shared_ptr<Job> job = jobs_.front();
    if (--job->wanted == 0) jobs_.pop_front();
    ++job->active;
    lock.unlock();
    (*job->task)();
    lock.lock();
    if (--job->active == 0) job->done.notify_all();
  }
}

void WorkerPool::run(const std::function<void()>& task, unsigned helpers) {
  helpers = std::min(helpers, capacity_);
  std::shared_ptr<Job> job;
  if (helpers > 0) {
    std::lock_guard lock(mutex_);
    job = std::make_shared<Job>();
    job->task = &task;
    job->wanted = helpers;
    jobs_.push_back(job);
    // Start the threads this job could use beyond the free ones, up to the capacity (a new
    // thread counts itself free once it waits).
    const unsigned missing = helpers > idle_ ? helpers - idle_ : 0;
    for (unsigned i = 0; i < missing && threads_.size() < capacity_; ++i) {
      threads_.emplace_back([this] { work(); });
    }
  }
  if (!job) {
    task();
    return;
  }
  wake_.notify_all();
  // However the caller's run ends, the job is closed (helpers that have not started on it by
  // then never will) and the helpers inside it are waited for: `task` lives on our stack.
  struct Close {
    WorkerPool& pool;
    const std::shared_ptr<Job>& job;
    ~Close() {
      std::unique_lock lock(pool.mutex_);
      auto it = std::find(pool.jobs_.begin(), pool.jobs_.end(), job);
      if (it != pool.jobs_.end()) pool.jobs_.erase(it);
      job->done.wait(lock, [this] { return job->active == 0; });
    }
  } close{*this, job};
  task();
}

}  // namespace qp::api
