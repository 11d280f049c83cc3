// SPDX-License-Identifier: MIT
// Runs a loaded scene through a vertexpipe::Plan: the common path of `vertexpipe run`, the
// renderer and the tests.
#pragma once

#include <string>

#include "meshdata.h"
#include "result.h"
#include "scene.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::io {

// A core-library Status as text: "kShortStream: streams.normal[2]: ...".
std::string describeStatus(const Status& status);

// Creates the plan for the scene (scene.workload.scene, scene.options), sets the frame and runs
// every vertex into `outputs` (allocated here). `plan` receives the plan, e.g. for describe().
Result runScene(const LoadedScene& scene, Plan* plan, meshdata::OutputData* outputs);

}  // namespace vertexpipe::io
