// SPDX-License-Identifier: MIT
#include "pool.h"

#include "timer.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define VERTEXPIPE_BENCH_PAUSE() _mm_pause()
#else
#define VERTEXPIPE_BENCH_PAUSE() std::this_thread::yield()
#endif

namespace vertexpipe::bench {
namespace {

// Spin briefly, then yield, so that an oversubscribed machine still makes progress.
void backOff(unsigned* spins) {
  if (++*spins < 4096)
    VERTEXPIPE_BENCH_PAUSE();
  else
    std::this_thread::yield();
}

}  // namespace

WorkerPool::WorkerPool(size_t threads, const std::vector<int>& cpus, bool pin) {
  for (size_t w = 1; w < threads; ++w) {
    const int cpu = cpus.empty() ? 0 : cpus[w % cpus.size()];
    workers_.emplace_back([this, w, cpu, pin] { workerLoop(w, cpu, pin); });
  }
  unsigned spins = 0;
  while (started_.load(std::memory_order_acquire) != workers_.size()) backOff(&spins);
  pinned_ = pin && !pin_failed_.load();
}

WorkerPool::~WorkerPool() {
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  for (std::thread& t : workers_) t.join();
}

void WorkerPool::runShare(size_t worker) {
  const size_t stride = threads();
  for (size_t i = worker; i < job_count_; i += stride) job_(context_, i);
}

void WorkerPool::workerLoop(size_t worker, int cpu, bool pin) {
  if (pin && !pinThisThread(cpu)) pin_failed_.store(true);
  uint64_t seen = generation_.load(std::memory_order_acquire);
  started_.fetch_add(1, std::memory_order_release);
  for (;;) {
    unsigned spins = 0;
    uint64_t now;
    while ((now = generation_.load(std::memory_order_acquire)) == seen) backOff(&spins);
    seen = now;
    if (stop_.load(std::memory_order_relaxed)) return;
    runShare(worker);
    remaining_.fetch_sub(1, std::memory_order_acq_rel);
  }
}

void WorkerPool::submit(void* user, size_t job_count, void (*job)(void*, size_t), void* context) {
  WorkerPool& pool = *static_cast<WorkerPool*>(user);
  pool.job_count_ = job_count;
  pool.job_ = job;
  pool.context_ = context;
  pool.remaining_.store(pool.workers_.size(), std::memory_order_relaxed);
  pool.generation_.fetch_add(1, std::memory_order_release);
  pool.runShare(0);
  unsigned spins = 0;
  while (pool.remaining_.load(std::memory_order_acquire) != 0) backOff(&spins);
}

}  // namespace vertexpipe::bench
