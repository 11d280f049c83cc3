// SPDX-License-Identifier: MIT
// Internal: the stream checks of Plan::bind() and scanSkinning(): presence, length, stride and
// overlap of every stream a scene needs. Fields are named "in.normal[2]", "out.texcoord[1]".
#pragma once

#include <cstddef>

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::detail {

// Presence, length and emptiness of every input stream for `vertex_count` vertices, plus the
// byte-size overflow checks.
Status checkInputs(const SceneDesc& scene, const InputStreams& in, size_t vertex_count);

// checkInputs() plus the outputs and overlap between any output and any other stream.
Status checkStreams(const SceneDesc& scene, const InputStreams& in, const OutputStreams& out,
                    size_t vertex_count);

}  // namespace vertexpipe::detail
