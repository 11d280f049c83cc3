// SPDX-License-Identifier: MIT
// One benchmark case: a kernel (the Plan on one ISA and precision, the float reference, or the
// naive loop) on one mesh and scene, timed, then checked against the double reference.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include "machine.h"
#include "roofline.h"
#include "timer.h"
#include "workload.h"

namespace vertexpipe::bench {

enum class Kernel { kPlan, kReference, kNaive };
const char* kernelName(Kernel kernel);  // "plan", "reference", "naive"

struct CaseSpec {
  std::string section;  // "main", "stages", "sizes", "threads", "scene"
  // Cases of one group share a mesh and a scene (up to the precision mode): their speed-ups
  // divide by the group's reference and naive cases.
  std::string group;
  std::string label;  // the stage-cost row ("+ normalize"), or empty
  BenchMesh* mesh = nullptr;
  SceneDesc scene;
  glm::mat4 texture{1.0f};
  Kernel kernel = Kernel::kPlan;
  Isa isa = Isa::kScalar;
  size_t threads = 1;
  Placement placement = Placement::kStaggered;  // of the streams (the naive loop has its own)
};

struct CaseResult {
  CaseSpec spec;
  std::string workload, isa, precision, stages;
  size_t vertices = 0;
  bool ran = false;  // false: the case could not be set up (see error)
  std::string error;
  Timing timing;
  double bytes_per_vertex = 0, ops_per_vertex = 0;
  double ns_per_vertex = 0, mvps = 0, gbps = 0;
  double speedup_reference = 0, speedup_naive = 0;  // 0: no baseline in the group
  std::string bound;                                // "memory" or "compute": which roofline applies
  double roof_mvps = 0, roof_percent = 0;
  Accuracy accuracy;
  uint64_t checksum = 0;
  size_t page_offsets = 0;  // distinct offsets in a 4 KiB page the case's streams start at
  bool passed() const { return ran && accuracy.passed; }
  // Whether the run fails because of this case: a wrong result, or a plan that could not be
  // set up (a baseline that does not cover a scene is merely not applicable).
  bool failed() const { return !passed() && (ran || spec.kernel == Kernel::kPlan); }
};

// What the case is, for messages: "float reference", "naive loop" or "plan avx2 refined", then
// the section, the table row's label, the workload and the vertex count.
std::string describeCase(const CaseResult& r);

// One line per failed case ("<describeCase>: <what failed>"), or an empty string.
std::string failureSummary(const std::vector<CaseResult>& results);

struct Context {
  Clock clock;
  Roofline roofline;
  Machine machine;
  TimingOptions timing;
  std::vector<int> worker_cpus;  // where thread-scaling workers run
  bool pin = true;
};

CaseResult runCase(const CaseSpec& spec, Context& context);

// Fills the speed-up columns of `results` from each group's reference and naive cases (the
// single-thread ones).
void fillSpeedups(std::vector<CaseResult>& results);

}  // namespace vertexpipe::bench
