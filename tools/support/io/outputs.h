// SPDX-License-Identifier: MIT
// Writes a run's per-vertex outputs: CSV (a header row `index`, then px,py,pz camera-space
// position, cx,cy,cz,cw clip, nx,ny,nz normal, s,t,r,q texcoord, tx,ty,tz,tw tangent and its
// handedness, bx,by,bz bitangent, only the columns the scene asked for, values with 9
// significant digits so floats round-trip) or binary little-endian PLY with the same names as
// float vertex properties. The outputs are those of meshdata::OutputData::allocate(scene, n).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "meshdata.h"
#include "result.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::io {

enum class OutputFormat { kCsv, kPly };

// "csv" or "ply" (case-insensitive); false otherwise.
bool parseOutputFormat(const std::string& name, OutputFormat* out);

// The column names the scene's outputs produce, in file order.
std::vector<std::string> outputColumns(const SceneDesc& scene);

// Writes the first `vertex_count` vertices of `outputs`; fails if a column is shorter.
Result writeOutputs(const SceneDesc& scene, const meshdata::OutputData& outputs,
                    size_t vertex_count, OutputFormat format, std::ostream& out);
Result writeOutputsFile(const SceneDesc& scene, const meshdata::OutputData& outputs,
                        size_t vertex_count, OutputFormat format, const std::string& path);

}  // namespace vertexpipe::io
