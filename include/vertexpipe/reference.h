// SPDX-License-Identifier: MIT
// The scalar reference pipeline: plain GLM code, one function per stage, not fused, templated
// on float and double. It is the oracle of the accuracy tests (double) and the baseline of the
// benchmark (float). It follows docs/semantics.md literally and shares no code with the SIMD
// kernels. It is built without fused multiply-add contraction.
//
// The reference trusts its inputs (run the Plan's bind() or scanSkinning() to check them),
// except that it clamps bone indices exactly as the kernels do. It ignores
// SceneDesc::precision: it computes in T with ordinary IEEE operations.
//
// The entry points below are the whole-pipeline interface used by tests, bench and tools;
// the per-stage functions are declared after them.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::reference {

// Output arrays in precision T, laid out like OutputStreams: component c of vertex i is
// position[c][i] and so on. Null arrays are not written. Indexed by absolute vertex index.
template <class T>
struct OutputArrays {
  T* position[3] = {};
  T* clip[4] = {};
  T* normal[3] = {};
  T* texcoord[4] = {};
};

// The frame's constants prepared in precision T: view folded into the palette (or the world
// matrix), normal matrices per the scene's NormalMatrixMode (with the cofactor fallback).
template <class T>
struct Frame {
  std::vector<glm::mat<4, 4, T>> skin;    // view * bone[i] (influences > 0) or view * world
  std::vector<glm::mat<3, 3, T>> normal;  // normal matrix of each entry of `skin`
  glm::mat<4, 4, T> projection{1};
  glm::mat<4, 4, T> texture{1};
};

template <class T>
Frame<T> prepareFrame(const SceneDesc& scene, const FrameConstants& frame);

// Runs every stage the scene asks for on vertices [first, first + count), writing the
// outputs the scene lists into `out` (each array needs first + count elements).
template <class T>
void run(const SceneDesc& scene, const Frame<T>& frame, const InputStreams& in, size_t first,
         size_t count, const OutputArrays<T>& out);

// Owning output storage for run(): allocates the arrays the scene's outputs need.
template <class T>
struct OutputBuffers {
  std::vector<T> position[3], clip[4], normal[3], texcoord[4];
  void allocate(const SceneDesc& scene, size_t vertex_count);
  OutputArrays<T> arrays();
};

}  // namespace vertexpipe::reference
