// SPDX-License-Identifier: MIT
// Scene files: a JSON document naming the mesh, the frame (animation time, world, camera,
// projection) and what the scene requires of the pipeline. Every key is optional unless marked;
// unknown keys and bad values are errors that give the key's JSON pointer, e.g.
// "torus.json: /camera/eye/1: expected a number".
//
// Every number is read as a float: one beyond the float range (about 3.4028235e38; JSON has no
// infinity or NaN) is an error, "torus.json: /camera/eye/0: 1e+39 is outside the float range",
// and so is a matrix computed from the numbers that leaves it (the lookAt of a far eye, a
// projection whose near and far, or left and right, are a few ulps apart).
//
// {
//   "mesh": "torus.obj",            // required; relative to the scene file, or "builtin:torus",
//                                   // "builtin:sphere", "builtin:tube" (meshdata generators)
//   "time": 0.5,                    // animation time in seconds (skinned meshes), default 0
//   "animation": 0,                 // which animation of the file, default 0
//   "handedness": "left",           // "left" (Direct3D, default) or "right" (OpenGL)
//   "world": {"translate": [x,y,z], "rotate": {"axis": [x,y,z], "degrees": d},
//             "scale": s or [x,y,z]}           // applied T * R * S; or {"matrix": [16 floats]}
//   "camera": {"eye": [..], "target": [..], "up": [..]}   // lookAt of the scene's handedness,
//             or {"matrix": [16 floats]}                   // the view matrix
//   "projection": {"type": "perspective", "fov_y_degrees": 50, "aspect": 1.333, "near": 0.1,
//                  "far": 100}      // left-handed: depth 0..1 (D3D); right-handed: -1..1 (GL)
//              or {"type": "orthographic", "left","right","bottom","top","near","far"}
//              or {"matrix": [16 floats]}
//   "skinning": {"influences": 0..8 (default: the mesh's: its widest vertex's count, the
//                narrower vertices weighted 0 in the slots past theirs, which one plan of the
//                widest count adds as zero; fewer than the mesh's: each vertex's that many
//                largest, renormalised to sum 1), "weights": "explicit" |
//                "implicit_last", "index_type": "u8" | "u16" (default: u8 when it fits),
//                "normal_matrix": "inverse_transpose" | "bone_matrix"},
//   "normals": "file",              // "file" (default): the mesh file's normals as they are,
//                                   // zero and unnormalised ones too, computed from the faces
//                                   // only for vertices the file gives none (mesh_io.h);
//                                   // "recompute": computed from the faces for every vertex
//                                   // (the builtin meshes' too)
//   "normalize": true,
//   "texgen": {"mode": "none" | "pass_through" | "camera_normal" | "camera_position" |
//                      "reflection" | "sphere_map", "viewer": "local" | "orthogonal"},
//                                   // pass_through: the mesh's own (u, v); an error if the
//                                   // mesh has no texture coordinates
//   "texture": {"matrix": [16 floats]                  // column-major, GLM order
//               or "sphere_map": {"source": "linear" | "exact", "scale": 0.25,
//                   "trim": 0.99 or {"texels": 256, "margin": 1},
//                   "ellipse": [x, y], "atlas": {"columns": a, "rows": b, "column": i, "row": j}},
//               "count": 2..4, "projected": false, "divide_per_vertex": false},
//   "tangents": {"orthogonalize": false, "normalize": true, "sign": "flip" | "copy"},
//                                   // SceneDesc::orthogonalize_tangent, normalize_tangent,
//                                   // tangent_sign (flip: kFlipWhenMirrored, the default;
//                                   // copy: kCopy); orthogonalize needs a tangent or bitangent
//                                   // output
//   "morph": {"renormalize": false, "weights": [w0, w1, ..]},
//                                   // the mesh's morph targets (glTF) always run, dense, with
//                                   // the position deltas if the targets have them and the
//                                   // scene uses positions, the normal deltas if they have them
//                                   // and the scene computes normals, the tangent deltas if
//                                   // they have them and the scene writes tangents; weights: one
//                                   // per target, instead of the mesh's at "time"; renormalize:
//                                   // SceneDesc::morph.renormalize, an error unless normals or
//                                   // tangents are morphed. More than 64 targets
//                                   // (kMaxMorphTargets) is an error naming the mesh file.
//   "outputs": ["position", "clip", "normal", "texcoord", "tangent", "bitangent"],
//                                   // default ["position"]; tangent and bitangent need a mesh
//                                   // with tangents (glTF TANGENT), an error naming /outputs
//                                   // otherwise
//   "precision": "fast" | "refined" | "exact" | "deterministic",  // default "refined"
//   "isa": "auto" | "scalar" | "sse4.1" | "avx2" | "avx512"       // default "auto"
// }
//
// Matrices written as 16 numbers are column-major (GLM storage), which is also the order of a
// Direct3D D3DMATRIX's 16 floats (see vertexpipe.h). The sphere-map texture matrix's handedness
// is the scene's.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include "mesh_io.h"
#include "meshdata.h"
#include "result.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::io {

// The parsed file, before the mesh is loaded. Pure data: parseScene() reads no other file.
// The plan options of the tool's scenes: the environment may choose an automatic ISA.
inline PlanOptions harnessOptions() {
  PlanOptions options;
  options.honour_environment = true;
  return options;
}

struct SceneSpec {
  std::string mesh;       // as written in the file ("torus.obj", "builtin:torus")
  std::string mesh_path;  // resolved against the scene's directory; == mesh for builtins
  double time_seconds = 0.0;
  uint32_t animation = 0;
  bool influences_from_mesh = true;  // "skinning/influences" absent: use the mesh's
  bool index_type_from_mesh = true;  // "skinning/index_type" absent: u8 when bones fit
  Normals normals = Normals::kFile;  // "normals": the file's, or recomputed from the faces
  bool morph_renormalize = false;    // "morph/renormalize"
  bool morph_weights_given = false;  // "morph/weights" present: these, not the mesh's
  std::vector<float> morph_weights;
  SceneDesc scene;  // influences/bone_count/index_type completed by buildScene()
  // The ISA. The tool is a harness: with "auto" it lets VERTEXPIPE_ISA choose (the library's
  // default is not to).
  PlanOptions options = harnessOptions();
  glm::mat4 world{1.0f}, view{1.0f}, projection{1.0f}, texture{1.0f};
};

// The scene ready to run: the mesh loaded, SceneDesc completed from the mesh, the palette at
// the scene's time with the world matrix folded in. workload.frame() gives the FrameConstants.
struct LoadedScene {
  std::string source;  // the scene file (or the name given to the parser)
  SceneSpec spec;
  meshdata::Workload workload;
  PlanOptions options;
  Skinning skinning;   // the load report of a skinned mesh
  std::string loader;  // "builtin", "openmesh" or "assimp"
};

// Parses JSON text; `name` is used in messages and its directory resolves the mesh path.
Result parseScene(const std::string& text, const std::string& name, SceneSpec* out);
// Loads the spec's mesh and completes the scene. Fails if the scene asks for more influences
// than the mesh has, for texgen pass_through on a mesh without texture coordinates, for a
// tangent or bitangent output on a mesh without tangents, for morph weights unlike the mesh's
// target count, or if the mesh has more than kMaxMorphTargets targets.
Result buildScene(const SceneSpec& spec, const std::string& name, LoadedScene* out);
// Reads the file, then parseScene() and buildScene().
Result loadScene(const std::string& path, LoadedScene* out);

}  // namespace vertexpipe::io
