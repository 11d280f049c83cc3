// SPDX-License-Identifier: MIT
// The speed-for-accuracy trade (issue 5 item 1): for each precision mode x ISA, the error of
// every output against the double reference, over the default torus, the synthetic skinned
// mesh, a sweep of random unit normals and view directions, and the skinned mesh morphed with
// tangents (the tangent frame's errors), beside the mode's speed.
#pragma once

#include <string>
#include <vector>

#include "measure.h"

namespace vertexpipe::accuracy_tool {

// Random unit normals and view directions: identity world and view, P_c a random direction at
// a log-uniform distance in [0.1, 100], N a random unit vector, exact sphere map with a local
// viewer, normalized normals.
meshdata::Workload sweepWorkload(size_t vertices, uint64_t seed = 0x5a5a);

// The synthetic skinned mesh (meshdata::skinnedScene) with 8 dense morph targets carrying
// position, normal and tangent deltas (weights of both signs, one zero, one above 1), and the
// tangent frame: normal, tangent and bitangent outputs, normalized, besides its reflection.
meshdata::Workload morphTangentWorkload(size_t vertices, uint64_t seed = 0x7a76);

// The frame of `w`, with its mesh's morph weights (MeshData::morph_weights) when it has any.
FrameConstants workloadFrame(const meshdata::Workload& w);

struct TradeRow {
  Isa isa;
  Precision precision;
  double ns_per_vertex = -1.0;  // the workload's own scene, median
  // position, normal, texcoord (the workload's texgen), tangent and bitangent (if it has them)
  metrics::OutputErrors outputs;
  metrics::DirectionErrors reflection;  // R through an identity texture matrix
};

struct TimingOptions {
  int samples = 9;
  double min_sample_seconds = 0.01;
};

// Measures every supported ISA x precision on `w`. Returns false (with `error`) if a plan
// cannot be built or run.
bool measureTrade(const meshdata::Workload& w, const TimingOptions& timing,
                  std::vector<TradeRow>* rows, std::string* error);

std::string tradeTable(const std::vector<TradeRow>& rows);
// The tangent frame of a workload with tangents: tangent angle and |len-1|, w mismatches, the
// bitangent and the normal, beside the position.
std::string tangentTable(const std::vector<TradeRow>& rows);

// Per precision mode, the worst over every ISA and workload given: texels at 1024 and 2048,
// normal and reflection errors, and the speed on `speed_workload_rows` (the skinned mesh).
std::string tradeSummaryTable(const std::vector<std::vector<TradeRow>>& workloads,
                              const std::vector<TradeRow>& speed_workload_rows);

}  // namespace vertexpipe::accuracy_tool
