// SPDX-License-Identifier: MIT
// Internal: scene validation and the stream checks shared by Plan::bind() and scanSkinning().
#pragma once

#include <cstddef>

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::detail {

// Checks every SceneDesc field; the error names the field ("scene.influences").
Status validateScene(const SceneDesc& scene);

// Weights stored per vertex: influences (explicit) or influences - 1 (implicit last).
uint32_t storedWeights(const SceneDesc& scene);

// Presence, length and emptiness of every input stream for `vertex_count` vertices, plus the
// byte-size overflow checks. Fields are named "in.normal[2]".
Status checkInputs(const SceneDesc& scene, const InputStreams& in, size_t vertex_count);

// checkInputs() plus the outputs ("out.texcoord[1]") and overlap between any output and any
// other stream.
Status checkStreams(const SceneDesc& scene, const InputStreams& in, const OutputStreams& out,
                    size_t vertex_count);

}  // namespace vertexpipe::detail
