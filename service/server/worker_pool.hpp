#pragma once
/// A few threads for the calls that may run long (the query kernels, OpenSession with a
/// replay, map exports), so that they never hold gRPC's callback threads: those stay free
/// for health checks, streams and short calls, and a long call can learn that its client
/// went away (OnCancel only reaches a reactor once its method has returned).
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace pose::service {

class WorkerPool {
 public:
  /// `threads` >= 1.
  explicit WorkerPool(int threads);
  /// Runs what is queued, then joins.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Queues `job` (run once, on one of the threads, in submission order).
  void submit(std::function<void()> job);

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace pose::service
