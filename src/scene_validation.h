// SPDX-License-Identifier: MIT
// Internal: the checks of a SceneDesc, shared by Plan::create(), MeshBuffers, scanSkinning()
// and requiredStreams().
#pragma once

#include <cstdint>

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::detail {

// Checks every SceneDesc field; the error names the field ("scene.influences").
Status validateScene(const SceneDesc& scene);

// Weights stored per vertex: influences (explicit) or influences - 1 (implicit last).
uint32_t storedWeights(const SceneDesc& scene);

}  // namespace vertexpipe::detail
