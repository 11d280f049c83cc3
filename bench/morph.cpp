// SPDX-License-Identifier: MIT
#include "morph.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "meshdata.h"
#include "rounds.h"
#include "vertexpipe/reference.h"

namespace vertexpipe::bench {
namespace {

// The separate pass an engine without a morph stage runs: P' = P + sum_k w_k dP_k and N'
// likewise, vertex by vertex in plain scalar code (kept scalar: the baseline of the goal is a
// scalar pass, not whatever the compiler's vectorizer makes of it).
#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("no-tree-vectorize")))
#endif
void scalarMorph(size_t n, const float* const* base, const std::vector<const float*>& deltas,
                 const std::vector<float>& weights, float* const* morphed) {
  const size_t targets = weights.size();
  for (size_t v = 0; v < n; ++v) {
    for (int c = 0; c < 6; ++c) {
      float sum = base[c][v];
      for (size_t k = 0; k < targets; ++k) sum += weights[k] * deltas[k * 6 + c][v];
      morphed[c][v] = sum;
    }
  }
}

struct Contender {
  const char* label;
  Timed timed;
  std::string check;
};

CaseResult resultOf(const Contender& c, const SceneDesc& scene, const MorphOptions& o, size_t n,
                    double bytes_per_vertex) {
  CaseResult r;
  r.spec.section = "morph";
  r.spec.group = "morph " + std::to_string(n);
  r.spec.label = c.label;
  r.spec.scene = scene;
  r.spec.kernel = Kernel::kPlan;
  r.spec.isa = o.isa;
  r.workload = "skinned synthetic";
  r.isa = isaName(o.isa);
  r.precision = precisionName(scene.precision);
  r.vertices = n;
  r.bytes_per_vertex = bytes_per_vertex;
  r.ran = !c.timed.seconds.empty();
  std::vector<double> t = c.timed.seconds;
  if (r.ran) {
    r.timing.samples = t.size();
    r.timing.runs_per_sample = c.timed.calls;
    r.timing.min = *std::min_element(t.begin(), t.end());
    r.timing.max = *std::max_element(t.begin(), t.end());
    r.timing.median = median(t);
    const double vertices = static_cast<double>(n);
    r.ns_per_vertex = r.timing.median * 1e9 / vertices;
    r.mvps = vertices / r.timing.median * 1e-6;
    r.gbps = bytes_per_vertex * vertices / r.timing.median * 1e-9;
  }
  r.accuracy.passed = c.check.empty();
  r.accuracy.failure = c.check;
  return r;
}

std::string ratioText(const RatioStats& r) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.2f [%.2f, %.2f]", r.median, r.q1, r.q3);
  return buffer;
}

}  // namespace

std::vector<CaseResult> runMorphSection(const Context& context, const MorphOptions& o) {
  std::vector<CaseResult> results;
  for (size_t n : o.sizes) {
    meshdata::Workload w = meshdata::skinnedScene(n, o.bones, o.influences);
    SceneDesc plain = w.scene;
    SceneDesc scene = plain;
    scene.morph.targets = o.targets;
    scene.morph.normals = true;

    // Deltas: small, every target moving every vertex; weights all non-zero. One block holds
    // every stream, one after the other with a cache line between them, as a loader that
    // allocates a target's streams together stores them: streams that all start at the same
    // offset within a page (one allocation each, page-aligned) would share a few L1 sets.
    meshdata::Rng rng(0x6d6f7270);
    const size_t streams = size_t{o.targets} * 6, pitch = n + 16;
    std::vector<float> storage(streams * pitch);
    for (float& x : storage) x = rng.uniform(-0.05f, 0.05f);
    std::vector<float*> delta(streams);
    for (size_t i = 0; i < streams; ++i) delta[i] = storage.data() + i * pitch;
    std::vector<float> weights;
    for (uint32_t k = 0; k < o.targets; ++k) weights.push_back(0.1f + 0.8f * rng.uniform());
    std::vector<MorphTarget> targets(o.targets);
    std::vector<const float*> delta_pointers;
    for (uint32_t k = 0; k < o.targets; ++k) {
      for (int c = 0; c < 3; ++c) {
        targets[k].position[c] = {delta[k * 6 + c], n};
        targets[k].normal[c] = {delta[k * 6 + 3 + c], n};
      }
      for (int c = 0; c < 6; ++c) delta_pointers.push_back(delta[k * 6 + c]);
    }
    FrameConstants frame = w.frame();
    FrameConstants morph_frame = frame;
    morph_frame.morph_weights = weights.data();
    morph_frame.morph_weight_count = weights.size();
    InputStreams in = w.mesh.streams(scene);
    in.morph_targets = targets.data();
    in.morph_target_count = targets.size();
    const InputStreams plain_in = w.mesh.streams(plain);

    // The separate pass's P' and N', which the plain plan then reads as its inputs.
    std::vector<float> morphed[6];
    float* morphed_pointers[6];
    const float* base[6];
    for (int c = 0; c < 6; ++c) {
      morphed[c].assign(n, 0.0f);
      morphed_pointers[c] = morphed[c].data();
      base[c] = c < 3 ? w.mesh.position[c].data() : w.mesh.normal[c - 3].data();
    }
    InputStreams separate_in = plain_in;
    for (int c = 0; c < 3; ++c) {
      separate_in.position[c] = {morphed[c].data(), n};
      separate_in.normal[c] = {morphed[3 + c].data(), n};
    }

    PlanOptions options;
    options.isa = o.isa;
    Plan fused, skin;
    if (!Plan::create(scene, options, &fused) || !Plan::create(plain, options, &skin) ||
        !fused.setFrame(morph_frame) || !skin.setFrame(frame)) {
      std::printf("\n== morph: %zu vertices: FAIL: plans could not be set up\n", n);
      continue;
    }
    reference::OutputBuffers<float> fused_out, separate_out, skin_out;
    fused_out.allocate(scene, n);
    separate_out.allocate(plain, n);
    skin_out.allocate(plain, n);
    Binding fused_binding, separate_binding, skin_binding;
    const bool bound =
        fused.bind(in, meshdata::outputStreamsOf(fused_out), n, &fused_binding).ok() &&
        skin.bind(separate_in, meshdata::outputStreamsOf(separate_out), n, &separate_binding)
            .ok() &&
        skin.bind(plain_in, meshdata::outputStreamsOf(skin_out), n, &skin_binding).ok();
    if (!bound) {
      std::printf("\n== morph: %zu vertices: FAIL: bind\n", n);
      continue;
    }

    Contender contenders[3] = {{"fused morph + skin", {}, {}},
                               {"scalar morph pass, then skin", {}, {}},
                               {"skin only (no morph)", {}, {}}};
    contenders[0].timed.run = [&] { (void)fused.run(fused_binding, 0, n); };
    contenders[1].timed.run = [&] {
      scalarMorph(n, base, delta_pointers, weights, morphed_pointers);
      (void)skin.run(separate_binding, 0, n);
    };
    contenders[2].timed.run = [&] { (void)skin.run(skin_binding, 0, n); };
    for (Contender& c : contenders) c.timed.run();

    // The fused positions against the double reference, and against the separate pass.
    reference::OutputBuffers<double> want;
    want.allocate(scene, n);
    reference::run<double>(scene, reference::prepareFrame<double>(scene, morph_frame), in, 0, n,
                           want.arrays());
    double worst_reference = 0, worst_separate = 0;
    for (size_t v = 0; v < n; ++v) {
      double length2 = 0;
      for (int c = 0; c < 3; ++c) length2 += want.position[c][v] * want.position[c][v];
      const double scale = std::max(1.0, std::sqrt(length2));
      for (int c = 0; c < 3; ++c) {
        const double got = fused_out.position[c][v];
        worst_reference = std::max(worst_reference, std::fabs(got - want.position[c][v]) / scale);
        worst_separate =
            std::max(worst_separate, std::fabs(got - separate_out.position[c][v]) / scale);
      }
    }
    if (!(worst_reference <= 1e-5)) contenders[0].check = "position differs from the reference";
    if (!(worst_separate <= 1e-5)) contenders[1].check = "position differs from the fused run";

    std::vector<Timed*> timed;
    for (Contender& c : contenders) timed.push_back(&c.timed);
    const size_t rounds = runRounds(timed, context.clock, o.budget, false);
    // Bytes per vertex: P, N, 4 weights, 4 u8 indices, position and 2 texcoords out, and each
    // target's 6 deltas; the separate pass also writes and rereads P' and N'.
    const double base_bytes = 24 + 16 + 4 + 12 + 8;
    const double morph_bytes = 24.0 * o.targets;
    const double bytes[3] = {base_bytes + morph_bytes, base_bytes + morph_bytes + 48, base_bytes};

    std::printf(
        "\n== morph: %zu vertices, %u dense targets (P + N), %u influences, %s, %zu "
        "rounds\n",
        n, o.targets, o.influences, isaName(o.isa), rounds);
    std::printf("  %-32s %10s %10s %8s  %s\n", "contender", "M vert/s", "ns/vert", "GB/s", "check");
    for (int i = 0; i < 3; ++i) {
      CaseResult r = resultOf(contenders[i], scene, o, n, bytes[i]);
      std::printf("  %-32s %10.1f %10.2f %8.2f  %s\n", contenders[i].label, r.mvps, r.ns_per_vertex,
                  r.gbps, r.passed() ? "ok" : r.accuracy.failure.c_str());
      results.push_back(std::move(r));
    }
    std::printf("  fused over separate (x faster, median [q1, q3] of rounds): %s\n",
                ratioText(roundRatio(contenders[0].timed, contenders[1].timed)).c_str());
    std::printf(
        "  fused over skin only: %s; worst position error %.2g (reference), %.2g "
        "(separate)\n",
        ratioText(roundRatio(contenders[0].timed, contenders[2].timed)).c_str(), worst_reference,
        worst_separate);
    std::fflush(stdout);
  }
  return results;
}

}  // namespace vertexpipe::bench
