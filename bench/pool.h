// SPDX-License-Identifier: MIT
// A small pool of pinned worker threads behind vertexpipe::runParallel's JobSubmitter, the
// way an engine's job system would drive it. Workers spin (then yield) between batches, so a
// batch starts in well under a microsecond instead of a futex wake-up: the thread-scaling
// table measures the library, not the OS scheduler. Keep a pool alive only while measuring.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

namespace vertexpipe::bench {

class WorkerPool {
 public:
  // `threads` workers counting the calling thread (which takes part in every batch). With
  // `pin`, worker w runs on cpus[w % cpus.size()] (the caller pins itself).
  WorkerPool(size_t threads, const std::vector<int>& cpus, bool pin);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  size_t threads() const { return workers_.size() + 1; }
  bool pinned() const { return pinned_; }  // every worker's pinning succeeded

  // A vertexpipe::JobSubmitter (`user` is the pool): job i runs on worker i % threads().
  static void submit(void* user, size_t job_count, void (*job)(void* context, size_t i),
                     void* context);

 private:
  void runShare(size_t worker);
  void workerLoop(size_t worker, int cpu, bool pin);

  std::vector<std::thread> workers_;
  std::atomic<uint64_t> generation_{0};
  std::atomic<size_t> remaining_{0};
  std::atomic<size_t> started_{0};
  std::atomic<bool> pin_failed_{false};
  std::atomic<bool> stop_{false};
  bool pinned_ = false;
  // The current batch, published by the generation_ increment.
  size_t job_count_ = 0;
  void (*job_)(void*, size_t) = nullptr;
  void* context_ = nullptr;
};

}  // namespace vertexpipe::bench
