// SPDX-License-Identifier: MIT
// runParallel(): one plan over a mesh on several threads. Every vertex is computed
// independently, so splitting the range cannot change a byte of the output; ranges start on
// 64-vertex boundaries so each job's lane blocks (and cache lines of aligned streams) are the
// ones a single run would use.
#include "thread_hooks.h"

#if defined(__linux__)
#include <sched.h>
#endif

#include <algorithm>
#include <atomic>
#include <new>
#include <system_error>
#include <thread>
#include <vector>

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

constexpr size_t kRangeAlignment = 64;

std::atomic<detail::WorkerStartHook> g_worker_start_hook{nullptr};

// A new std::thread inherits the affinity of the thread that creates it, so a caller pinned to
// one CPU (as a benchmark's measuring thread or an engine's main thread often is) would get
// every worker on that same CPU. The workers get the CPUs the process had at start-up instead:
// the affinity of the thread that ran this file's static initialisers, the main thread before
// main() for a linked library, which is what taskset, numactl or a container's cpuset gave the
// process. sched_getaffinity of the process id at the time of the call would not do: it is the
// main thread's own mask, and the main thread is often the pinned caller.
#if defined(__linux__)
struct StartupAffinity {
  bool known = false;
  cpu_set_t cpus;
  StartupAffinity() { known = sched_getaffinity(0, sizeof cpus, &cpus) == 0; }
};
const StartupAffinity g_startup_affinity;

// If the start-up mask could not be read (more CPUs than cpu_set_t holds) or no longer
// intersects the CPUs the process may use, the worker keeps the inherited mask.
void allowStartupCpus() {
  if (g_startup_affinity.known) {
    (void)sched_setaffinity(0, sizeof g_startup_affinity.cpus, &g_startup_affinity.cpus);
  }
}
#else
void allowStartupCpus() {}
#endif

struct ParallelRun {
  const Plan* plan;
  const Pose* pose;  // null: the plan's own pose
  const Binding* binding;
  size_t blocks;  // 64-vertex blocks in the mesh, the last one possibly partial
  size_t jobs;
  Status* results;  // one per job
  Bounds* boxes;    // one per job, or null when the scene has no bounds

  // Job i gets blocks [i * blocks / jobs, (i + 1) * blocks / jobs): sizes differ by at most
  // one block, and no job is empty because jobs <= blocks.
  void runJob(size_t i) const {
    const size_t n = binding->vertex_count;
    const size_t first = std::min(n, (i * blocks / jobs) * kRangeAlignment);
    const size_t end = std::min(n, ((i + 1) * blocks / jobs) * kRangeAlignment);
    results[i] = run(first, end - first, boxes != nullptr ? &boxes[i] : nullptr);
  }
  Status run(size_t first, size_t count, Bounds* box) const {
    return pose != nullptr ? plan->run(*pose, *binding, first, count, box)
                           : plan->run(*binding, first, count, box);
  }

  static void entry(void* context, size_t i) {
    static_cast<const ParallelRun*>(context)->runJob(i);
  }

  // The body of a thread created here.
  void runOwnThread(size_t i) const {
    allowStartupCpus();
    if (const detail::WorkerStartHook hook = g_worker_start_hook.load(std::memory_order_acquire)) {
      hook(i);
    }
    runJob(i);
  }
};

// The caller's thread takes job 0; if the system refuses a thread, its jobs run here too.
void runOnOwnThreads(const ParallelRun& work) {
  std::vector<std::thread> threads;
  size_t spawned_until = 1;
  try {
    threads.reserve(work.jobs - 1);
    for (; spawned_until < work.jobs; ++spawned_until) {
      threads.emplace_back(&ParallelRun::runOwnThread, &work, spawned_until);
    }
  } catch (const std::system_error&) {
  } catch (const std::bad_alloc&) {
  }
  work.runJob(0);
  for (size_t i = spawned_until; i < work.jobs; ++i) work.runJob(i);
  for (std::thread& t : threads) t.join();
}

}  // namespace

void detail::setWorkerStartHook(WorkerStartHook hook) {
  g_worker_start_hook.store(hook, std::memory_order_release);
}

namespace {

Status runParallelWith(const Plan& plan, const Pose* pose, const Binding& binding, size_t job_count,
                       JobSubmitter submit, void* user, Bounds* bounds) {
  ParallelRun work{&plan, pose, &binding, 0, 0, nullptr, nullptr};
  // An empty range runs every check of run() (plan and pose ready, binding from this plan, a
  // box exactly when the scene asks for one) without touching memory, so a bad call fails before
  // any thread starts. Its box goes to a local: *bounds is written only on success.
  Bounds checked;
  if (Status s = work.run(0, 0, bounds != nullptr ? &checked : nullptr); !s) return s;
  const size_t n = binding.vertex_count;
  if (n == 0) {
    if (bounds != nullptr) *bounds = checked;  // the empty box
    return Status{};
  }
  const size_t blocks = n / kRangeAlignment + (n % kRangeAlignment != 0 ? 1 : 0);
  // hardware_concurrency() may return 0; treat a job count of 0 as "no parallelism".
  const size_t jobs = std::clamp<size_t>(job_count, 1, blocks);
  if (jobs == 1 && submit == nullptr) return work.run(0, n, bounds);

  // A job the submitter never runs keeps this status, so a lost job cannot pass as success.
  const Status not_run{ErrorCode::kInvalidRange, "submit", "the submitter did not run every job",
                       0};
  std::vector<Status> results;
  std::vector<Bounds> boxes;
  try {
    results.assign(jobs, not_run);
    if (bounds != nullptr) boxes.resize(jobs);
  } catch (const std::bad_alloc&) {
    return Status{ErrorCode::kOutOfMemory, "job_count", "cannot allocate the job results", jobs};
  }
  work.blocks = blocks;
  work.jobs = jobs;
  work.results = results.data();
  work.boxes = bounds != nullptr ? boxes.data() : nullptr;
  if (submit != nullptr) {
    submit(user, jobs, &ParallelRun::entry, &work);
  } else {
    runOnOwnThreads(work);
  }
  for (const Status& s : results) {
    if (!s) return s;
  }
  // The job boxes hold no NaN and no -0 (run() makes zero bounds +0), so their merge in any
  // order is the box one run over the mesh gives.
  if (bounds != nullptr) {
    Bounds merged;
    for (const Bounds& box : boxes) merged.merge(box);
    *bounds = merged;
  }
  return Status{};
}

}  // namespace

Status runParallel(const Plan& plan, const Pose& pose, const Binding& binding, size_t job_count,
                   JobSubmitter submit, void* user) {
  return runParallelWith(plan, &pose, binding, job_count, submit, user, nullptr);
}

Status runParallel(const Plan& plan, const Binding& binding, size_t job_count, JobSubmitter submit,
                   void* user) {
  return runParallelWith(plan, nullptr, binding, job_count, submit, user, nullptr);
}

Status runParallel(const Plan& plan, const Pose& pose, const Binding& binding, size_t job_count,
                   JobSubmitter submit, void* user, Bounds* bounds) {
  return runParallelWith(plan, &pose, binding, job_count, submit, user, bounds);
}

Status runParallel(const Plan& plan, const Binding& binding, size_t job_count, JobSubmitter submit,
                   void* user, Bounds* bounds) {
  return runParallelWith(plan, nullptr, binding, job_count, submit, user, bounds);
}

}  // namespace vertexpipe
