// SPDX-License-Identifier: MIT
// runParallel(): byte-identical to one run() for any job count, with its own threads or an
// engine's submitter; errors come back, and a submitter that drops a job is caught.
#include <gtest/gtest.h>

#if defined(__linux__)
#include <sched.h>
#endif

#include <atomic>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "plan_test_util.h"
#include "vertexpipe/vertexpipe.h"
#if !defined(VERTEXPIPE_SHARED)
#include "thread_hooks.h"  // the worker hook; a shared library hides it
#endif

namespace vertexpipe {
namespace {

using plantest::MeshBuffers;

// Runs the jobs last to first on the calling thread: any order must give the same bytes.
void reverseSubmitter(void* user, size_t job_count, void (*job)(void*, size_t), void* context) {
  ++*static_cast<int*>(user);
  for (size_t i = job_count; i-- > 0;) job(context, i);
}

// One std::thread per job, like a minimal job system.
void threadSubmitter(void* user, size_t job_count, void (*job)(void*, size_t), void* context) {
  ++*static_cast<int*>(user);
  std::vector<std::thread> workers;
  for (size_t i = 0; i < job_count; ++i) workers.emplace_back(job, context, i);
  for (std::thread& t : workers) t.join();
}

// Forgets the last job.
void lossySubmitter(void*, size_t job_count, void (*job)(void*, size_t), void* context) {
  for (size_t i = 0; i + 1 < job_count; ++i) job(context, i);
}

class ParallelFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = plantest::fullScene(64);
    scene_.texgen = TexGen::kSphereMap;
    scene_.outputs |= kOutputNormal | kOutputClip;
    bones_ = plantest::makeBones(64);
    ASSERT_TRUE(Plan::create(scene_, {}, &plan_));
    ASSERT_TRUE(plan_.setFrame(plantest::makeFrame(scene_, bones_)));
  }
  SceneDesc scene_;
  std::vector<glm::mat4> bones_;
  Plan plan_;
};

class RunParallel : public ParallelFixture, public ::testing::WithParamInterface<size_t> {};

TEST_P(RunParallel, ByteIdenticalToOneRun) {
  const size_t n = GetParam();
  MeshBuffers mesh(scene_, n);
  ASSERT_TRUE(plan_.run(mesh.in(), mesh.out(), n));
  const std::vector<float> single = mesh.outputBytes();
  Binding binding;
  ASSERT_TRUE(plan_.bind(mesh.in(), mesh.out(), n, &binding));
  for (size_t jobs :
       {size_t{0}, size_t{1}, size_t{2}, size_t{3}, size_t{7}, size_t{64}, size_t{1000}}) {
    for (int submitter = 0; submitter < 3; ++submitter) {
      SCOPED_TRACE("n=" + std::to_string(n) + " jobs=" + std::to_string(jobs) +
                   " submitter=" + std::to_string(submitter));
      mesh.fillOutputs(plantest::kSentinel);
      int calls = 0;
      JobSubmitter submit = submitter == 0   ? nullptr
                            : submitter == 1 ? reverseSubmitter
                                             : threadSubmitter;
      const Status s = runParallel(plan_, binding, jobs, submit, &calls);
      ASSERT_TRUE(s.ok()) << s.field << ": " << s.message;
      if (submit != nullptr && n > 0) {
        EXPECT_EQ(calls, 1);
      }
      const std::vector<float> parallel = mesh.outputBytes();
      ASSERT_EQ(parallel.size(), single.size());
      EXPECT_EQ(0, std::memcmp(parallel.data(), single.data(), single.size() * sizeof(float)));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(VertexCounts, RunParallel,
                         ::testing::Values(size_t{0}, size_t{1}, size_t{63}, size_t{64}, size_t{65},
                                           size_t{461}, size_t{5000}));

TEST_F(ParallelFixture, ErrorsComeBackAndWriteNothing) {
  MeshBuffers mesh(scene_, 300);
  Binding binding;
  ASSERT_TRUE(plan_.bind(mesh.in(), mesh.out(), mesh.n, &binding));
  Plan not_ready;
  ASSERT_TRUE(Plan::create(scene_, {}, &not_ready));
  Binding other;
  ASSERT_TRUE(not_ready.bind(mesh.in(), mesh.out(), mesh.n, &other));
  EXPECT_EQ(runParallel(not_ready, other, 4).code, ErrorCode::kPlanNotReady);
  EXPECT_STREQ(runParallel(plan_, other, 4).field, "binding.plan_id");
  for (float f : mesh.outputBytes()) ASSERT_EQ(f, plantest::kSentinel);
}

TEST_F(ParallelFixture, DroppedJobIsAnError) {
  MeshBuffers mesh(scene_, 300);
  Binding binding;
  ASSERT_TRUE(plan_.bind(mesh.in(), mesh.out(), mesh.n, &binding));
  const Status s = runParallel(plan_, binding, 4, lossySubmitter, nullptr);
  EXPECT_FALSE(s.ok());
  EXPECT_STREQ(s.field, "submit");
}

#if defined(__linux__) && !defined(VERTEXPIPE_SHARED)
// What the worker thread saw of its own affinity, from the worker start hook.
struct WorkerAffinity {
  std::atomic<int> calls{0};
  cpu_set_t cpus;
  bool read = false;
};
WorkerAffinity g_worker_affinity;

void recordWorkerAffinity(size_t) {
  g_worker_affinity.read =
      sched_getaffinity(0, sizeof g_worker_affinity.cpus, &g_worker_affinity.cpus) == 0;
  g_worker_affinity.calls.fetch_add(1);
}

// Puts the calling thread's affinity back and clears the hook, whatever the test did.
class RestoreAffinity {
 public:
  explicit RestoreAffinity(const cpu_set_t& cpus) : cpus_(cpus) {}
  ~RestoreAffinity() {
    sched_setaffinity(0, sizeof cpus_, &cpus_);
    detail::setWorkerStartHook(nullptr);
  }

 private:
  cpu_set_t cpus_;
};

// A caller pinned to one CPU: the thread runParallel starts must not inherit that pin, or both
// jobs share one CPU. The test looks at the worker's affinity mask, never at time.
TEST_F(ParallelFixture, OwnThreadsAreNotConfinedToAPinnedCaller) {
  cpu_set_t original;
  ASSERT_EQ(sched_getaffinity(0, sizeof original, &original), 0);
  if (CPU_COUNT(&original) < 2) GTEST_SKIP() << "this process may use one CPU only";
  RestoreAffinity restore(original);
  int pinned = 0;
  while (!CPU_ISSET(pinned, &original)) ++pinned;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(pinned, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);

  MeshBuffers mesh(scene_, 1000);
  Binding binding;
  ASSERT_TRUE(plan_.bind(mesh.in(), mesh.out(), mesh.n, &binding));
  detail::setWorkerStartHook(recordWorkerAffinity);
  ASSERT_TRUE(runParallel(plan_, binding, 2, nullptr));
  ASSERT_EQ(g_worker_affinity.calls.load(), 1);  // job 0 runs on the caller
  ASSERT_TRUE(g_worker_affinity.read);
  EXPECT_GE(CPU_COUNT(&g_worker_affinity.cpus), 2);
  // The worker may use every CPU the process started with (this test process was not narrowed
  // before the pin above).
  EXPECT_TRUE(CPU_EQUAL(&g_worker_affinity.cpus, &original));
  // The caller keeps its pin.
  cpu_set_t caller;
  ASSERT_EQ(sched_getaffinity(0, sizeof caller, &caller), 0);
  EXPECT_TRUE(CPU_EQUAL(&caller, &one));
}
#endif

}  // namespace
}  // namespace vertexpipe
