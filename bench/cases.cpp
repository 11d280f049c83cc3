// SPDX-License-Identifier: MIT
#include "cases.h"

#include <map>
#include <memory>

#include "naive.h"
#include "pool.h"

namespace vertexpipe::bench {
namespace {

void fillSpeed(CaseResult* r, const Context& context) {
  const double seconds = r->timing.median;
  const double n = static_cast<double>(r->vertices);
  r->ns_per_vertex = seconds * 1e9 / n;
  r->mvps = n / seconds * 1e-6;
  r->gbps = r->bytes_per_vertex * n / seconds * 1e-9;
  r->ops_per_vertex = opsPerVertex(r->spec.scene);
  // A mesh whose streams do not fit in the last-level cache streams from memory every run:
  // the memory roofline applies. A cache-resident one is limited by instruction issue.
  const size_t l3 = context.machine.l3_bytes != 0 ? context.machine.l3_bytes : (32u << 20);
  const double working_set = r->bytes_per_vertex * n;
  const Isa peak_isa = r->spec.kernel == Kernel::kPlan ? r->spec.isa : Isa::kScalar;
  if (working_set > static_cast<double>(l3)) {
    r->bound = "memory";
    r->roof_mvps = context.roofline.triad_bytes_per_second / r->bytes_per_vertex * 1e-6;
  } else {
    r->bound = "compute";
    r->roof_mvps = context.roofline.peakFor(peak_isa) * static_cast<double>(r->spec.threads) /
                   r->ops_per_vertex * 1e-6;
  }
  r->roof_percent = r->roof_mvps > 0 ? 100.0 * r->mvps / r->roof_mvps : 0.0;
}

// The plan is held to its precision mode's tolerances, the float baselines to float round-off
// on this mesh.
Tolerance toleranceOf(const CaseResult& r) {
  if (r.spec.kernel == Kernel::kPlan) return kernelTolerance(r.spec.scene.precision);
  return baselineTolerance(r.spec.mesh->blendCondition(r.spec.scene));
}

// Shared by the plan and the reference: time `run`, then consume and check what it wrote.
void timeAndCheck(CaseResult* r, Context& context, const std::function<void()>& run,
                  const OutputStreams& out) {
  BenchMesh& mesh = *r->spec.mesh;
  r->timing = measure(context.clock, run, context.timing);
  r->checksum = checksum(out, r->vertices);
  const reference::OutputBuffers<double>& ref =
      mesh.referenceOutputs(r->spec.scene, r->spec.texture);
  r->accuracy = checkAccuracy(r->spec.scene, toleranceOf(*r), out, ref, r->vertices);
  r->ran = true;
  fillSpeed(r, context);
}

// The case's streams, placed as spec.placement says; false, with r->error, where they cannot be.
bool makeStreams(CaseResult* r, CaseStreams* streams) {
  const CaseSpec& spec = r->spec;
  if (const std::string error = streams->create(*spec.mesh, spec.scene, spec.placement);
      !error.empty()) {
    r->error = error;
    return false;
  }
  r->page_offsets = streams->distinctPageOffsets();
  return true;
}

void runPlan(CaseResult* r, Context& context) {
  const CaseSpec& spec = r->spec;
  BenchMesh& mesh = *spec.mesh;
  Plan plan;
  PlanOptions options;
  options.isa = spec.isa;
  options.honour_environment = false;
  Status s = Plan::create(spec.scene, options, &plan);
  if (s) s = plan.setFrame(mesh.frame(spec.scene, spec.texture));
  CaseStreams streams;
  if (!makeStreams(r, &streams)) return;
  const InputStreams& in = streams.in();
  const OutputStreams& out = streams.out();
  Binding binding;
  if (s) s = plan.bind(in, out, r->vertices, &binding);
  if (!s) {
    r->error = std::string(errorCodeName(s.code)) + " " + s.field + ": " + s.message;
    return;
  }
  r->stages = plan.describe();
  r->bytes_per_vertex = bytesPerVertex(in, out);

  std::unique_ptr<WorkerPool> pool;
  if (spec.threads > 1)
    pool = std::make_unique<WorkerPool>(spec.threads, context.worker_cpus, context.pin);
  Status run_status;
  Bounds box;
  Bounds* bounds = spec.scene.bounds != BoundsSpace::kNone ? &box : nullptr;
  const auto run = [&] {
    const Status rs =
        pool ? runParallel(plan, binding, spec.threads, WorkerPool::submit, pool.get(), bounds)
             : plan.run(binding, 0, r->vertices, bounds);
    if (!rs && run_status) run_status = rs;
    clobberMemory(out.position[0].data);
  };
  timeAndCheck(r, context, run, out);
  if (!run_status) {
    r->accuracy.passed = false;
    r->accuracy.failure = std::string("run: ") + run_status.message;
  }
}

void runReference(CaseResult* r, Context& context) {
  const CaseSpec& spec = r->spec;
  BenchMesh& mesh = *spec.mesh;
  const reference::Frame<float> frame =
      reference::prepareFrame<float>(spec.scene, mesh.frame(spec.scene, spec.texture));
  CaseStreams streams;
  if (!makeStreams(r, &streams)) return;
  const InputStreams& in = streams.in();
  const OutputStreams& out = streams.out();
  reference::OutputArrays<float> arrays;
  for (int c = 0; c < 3; ++c) arrays.position[c] = out.position[c].data;
  for (int c = 0; c < 4; ++c) arrays.clip[c] = out.clip[c].data;
  for (int c = 0; c < 3; ++c) arrays.normal[c] = out.normal[c].data;
  for (int c = 0; c < 4; ++c) arrays.texcoord[c] = out.texcoord[c].data;
  reference::Box<float> box;
  if (spec.scene.bounds != BoundsSpace::kNone) arrays.bounds = &box;
  r->stages = "reference<float> (GLM, one function per stage)";
  r->bytes_per_vertex = bytesPerVertex(in, out);
  const auto run = [&] {
    reference::run<float>(spec.scene, frame, in, 0, r->vertices, arrays);
    clobberMemory(arrays.position[0]);
  };
  timeAndCheck(r, context, run, out);
}

void runNaive(CaseResult* r, Context& context) {
  const CaseSpec& spec = r->spec;
  BenchMesh& mesh = *spec.mesh;
  const meshdata::MeshData& data = mesh.workload().mesh;
  if (!NaiveLoop::supports(spec.scene, data)) {
    r->error = "the naive loop does not cover this scene";
    return;
  }
  NaiveLoop loop(spec.scene, data, mesh.frame(spec.scene, spec.texture));
  r->stages = "naive AoS GLM loop (mat4 blend, normalize, reflect)";
  r->bytes_per_vertex = loop.bytesPerVertex();
  BenchOutputs soa;
  soa.allocate(spec.scene, r->vertices);
  const OutputStreams out = soa.streams();
  const auto run = [&] {
    loop.run();
    clobberMemory(loop.outputs());
  };
  // The check needs SoA outputs: scatter after timing, then compare.
  r->timing = measure(context.clock, run, context.timing);
  loop.copyOutputs(out);
  r->checksum = checksum(out, r->vertices);
  r->accuracy = checkAccuracy(spec.scene, toleranceOf(*r), out,
                              mesh.referenceOutputs(spec.scene, spec.texture), r->vertices);
  r->ran = true;
  fillSpeed(r, context);
}

}  // namespace

const char* kernelName(Kernel kernel) {
  switch (kernel) {
    case Kernel::kPlan:
      return "plan";
    case Kernel::kReference:
      return "reference";
    case Kernel::kNaive:
      return "naive";
  }
  return "?";
}

CaseResult runCase(const CaseSpec& spec, Context& context) {
  CaseResult r;
  r.spec = spec;
  r.workload = spec.mesh->name();
  r.vertices = spec.mesh->vertexCount();
  switch (spec.kernel) {
    case Kernel::kPlan:
      r.isa = isaName(spec.isa);
      r.precision = precisionName(spec.scene.precision);
      runPlan(&r, context);
      break;
    case Kernel::kReference:
      r.isa = "reference";
      r.precision = "float";
      r.spec.isa = Isa::kScalar;
      r.spec.scene.precision = Precision::kExact;  // IEEE float throughout
      runReference(&r, context);
      break;
    case Kernel::kNaive:
      r.isa = "naive";
      r.precision = "float";
      r.spec.isa = Isa::kScalar;
      r.spec.scene.precision = Precision::kExact;
      runNaive(&r, context);
      break;
  }
  return r;
}

std::string describeCase(const CaseResult& r) {
  std::string what;
  switch (r.spec.kernel) {
    case Kernel::kPlan:
      what = "plan " + r.isa + " " + r.precision;
      break;
    case Kernel::kReference:
      what = "float reference";
      break;
    case Kernel::kNaive:
      what = "naive loop";
      break;
  }
  what += ", " + r.spec.section;
  if (!r.spec.label.empty()) what += " '" + r.spec.label + "'";
  what += ", " + r.workload + " " + std::to_string(r.vertices) + " vertices";
  if (r.spec.threads > 1) what += ", " + std::to_string(r.spec.threads) + " threads";
  if (r.spec.section == "placement") what += std::string(", ") + placementName(r.spec.placement);
  return what;
}

std::string failureSummary(const std::vector<CaseResult>& results) {
  std::string lines;
  for (const CaseResult& r : results) {
    if (!r.failed()) continue;
    lines += "  " + describeCase(r) + ": " + (r.ran ? r.accuracy.failure : r.error) + "\n";
  }
  return lines;
}

void fillSpeedups(std::vector<CaseResult>& results) {
  std::map<std::string, double> reference_ns, naive_ns;
  for (const CaseResult& r : results) {
    if (!r.ran || r.spec.threads != 1) continue;
    if (r.spec.kernel == Kernel::kReference) reference_ns[r.spec.group] = r.ns_per_vertex;
    if (r.spec.kernel == Kernel::kNaive) naive_ns[r.spec.group] = r.ns_per_vertex;
  }
  for (CaseResult& r : results) {
    if (!r.ran) continue;
    const auto ref = reference_ns.find(r.spec.group);
    const auto naive = naive_ns.find(r.spec.group);
    if (ref != reference_ns.end()) r.speedup_reference = ref->second / r.ns_per_vertex;
    if (naive != naive_ns.end()) r.speedup_naive = naive->second / r.ns_per_vertex;
  }
}

}  // namespace vertexpipe::bench
