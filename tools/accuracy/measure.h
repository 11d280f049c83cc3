// SPDX-License-Identifier: MIT
// What every table of the accuracy tool needs: a Plan run with a forced ISA, the double
// reference of the same inputs, a median timing, and the markdown formatting of errors.
#pragma once

#include <string>
#include <vector>

#include "meshdata.h"
#include "metrics.h"
#include "vertexpipe/reference.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::accuracy_tool {

// The ISAs this CPU supports (and this library was built with), scalar first.
std::vector<Isa> supportedIsas();
const std::vector<Precision>& allPrecisions();

// Runs `scene` over the whole mesh on `isa` (environment ignored). On failure returns false and
// sets `error` to the failing call and its status.
bool runPlan(const SceneDesc& scene, const FrameConstants& frame, const meshdata::MeshData& mesh,
             Isa isa, meshdata::OutputData* out, std::string* error);

reference::OutputBuffers<double> runReference(const SceneDesc& scene, const FrameConstants& frame,
                                              const meshdata::MeshData& mesh);

// Median over `samples` timings of plan.run() on the whole mesh, in nanoseconds per vertex of
// the thread's CPU time; each sample repeats the run until it lasts at least
// `min_sample_seconds`. Returns a negative
// value (and sets `error`) if the plan cannot be built or run.
double medianNsPerVertex(const SceneDesc& scene, const FrameConstants& frame,
                         const meshdata::MeshData& mesh, Isa isa, int samples,
                         double min_sample_seconds, std::string* error);

// Markdown cells: "1.2e-07", "0" for exact zeros, "inf (3)" when vertices were non-finite.
std::string formatError(double value, size_t non_finite = 0);
std::string formatMax(const metrics::ErrorStats& s);
std::string formatP999(const metrics::ErrorStats& s);
std::string formatFixed(double value, int decimals);

// A markdown table built row by row.
class MarkdownTable {
 public:
  explicit MarkdownTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void addRow(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  std::string str() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

// One line naming the machine and build: CPU model, ISAs, compiler.
std::string machineLine();

}  // namespace vertexpipe::accuracy_tool
