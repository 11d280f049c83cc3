// SPDX-License-Identifier: MIT
// Internal to vertexpipe_io: the child process that runs OpenMesh and Assimp, and the pipe
// format its answer comes back in (mesh_io.h describes both).
#pragma once

#include <cstddef>
#include <string>

#include "mesh_io.h"

namespace vertexpipe::io::detail {

// Loads the mesh with OpenMesh (the static formats) or Assimp (the others) in a forked child
// process under LoadOptions' limits; the answer is parsed as untrusted and checked.
Result loadInChildProcess(const char* data, size_t size, const std::string& path,
                          const std::string& name, const std::string& extension,
                          const LoadOptions& options, LoadedMesh* out);

// The pipe format, version 2 (1 carried 4 streamed influences and up to 8 kept ones apart), in
// host byte order (parent and child are one binary):
//   u32 magic "VPMW", u32 version, u64 body length, body, u32 magic "END1".
//   body: u8 outcome (0 loaded, 1 failed); failed: string message; loaded:
//     string loader, u8 normals_from_file, u8 texcoords_from_file, u64 computed_normals,
//     u64 missing_texcoords, u64 n, f32 position[3][n], normal[3][n], texcoord[2][n],
//     u64 triangle corner count c, u32 corners[c], u32 influences (0..8), u32 bone_count,
//     per influence u16 index[n] + f32 weight[n], f32 palette[bone_count][16], per bone
//     string name + f32 offset[16] + f32 bind_pose[16], string animation_name, f64
//     animation_seconds, u64 animation_count, u64 histogram[9], u64 vertices_over_limit, f32
//     largest_dropped_weight, u64 rigid_meshes.
//   A string is a u32 length (at most 65536) and its bytes.
// Tangents and morph targets are not carried: only the glTF loader reads them, in process.
std::string encodeAnswer(const Result& result, const LoadedMesh& loaded);
// Reads an answer as untrusted bytes: every count is bounded (vertices by max_vertices, arrays
// by the bytes that remain, before anything is allocated), the sizes must add up to the length
// exactly, and the mesh must then pass loadedMeshProblem(). `library` names the child's loader
// in messages. A failure the child reports comes back as it said, prefixed with the file name
// if the child left it out.
Result decodeAnswer(const char* data, size_t size, const std::string& name,
                    const std::string& library, const LoadOptions& options, LoadedMesh* out);

// Test hook: makes the next children misbehave (tests/io child_process_test.cpp). kNone is the
// default and what every caller but those tests leaves it at.
enum class ChildFault {
  kNone,
  kCrash,          // dies of SIGSEGV before answering
  kAbort,          // calls abort()
  kHang,           // sleeps past the wall-clock limit
  kSpin,           // burns CPU past the CPU limit
  kAllocate,       // allocates and touches memory until stopped
  kExitNonZero,    // exits with status 3 without answering
  kSilent,         // exits with status 0 without answering
  kGarbage,        // answers with random bytes
  kTruncate,       // answers with the first half of a valid answer
  kHugeCount,      // a valid header whose vertex count is 2^40
  kIndexPastMesh,  // a well-formed answer whose first triangle names a vertex past the mesh
  kFlood,          // writes without end
};
void setChildFaultForTesting(ChildFault fault);

}  // namespace vertexpipe::io::detail
