// SPDX-License-Identifier: MIT
#include "run_scene.h"

#include <vector>

namespace vertexpipe::io {

std::string describeStatus(const Status& status) {
  std::string text = errorCodeName(status.code);
  if (status.field != nullptr && status.field[0] != '\0') text += std::string(": ") + status.field;
  if (status.message != nullptr) text += std::string(": ") + status.message;
  if (status.value != 0) text += " (" + std::to_string(status.value) + ")";
  return text;
}

Result runScene(const LoadedScene& scene, Plan* plan, meshdata::OutputData* outputs) {
  const meshdata::Workload& w = scene.workload;
  if (Status s = Plan::create(w.scene, scene.options, plan); !s)
    return Result::failure(scene.source + ": plan: " + describeStatus(s));
  if (Status s = plan->setFrame(w.frame()); !s)
    return Result::failure(scene.source + ": frame: " + describeStatus(s));
  const size_t n = w.mesh.vertexCount();
  outputs->allocate(w.scene, n);
  std::vector<MorphTarget> morph_targets;
  if (Status s = plan->run(w.mesh.streams(w.scene, &morph_targets), outputs->streams(), n); !s)
    return Result::failure(scene.source + ": run: " + describeStatus(s));
  return Result::success();
}

}  // namespace vertexpipe::io
