// SPDX-License-Identifier: MIT
#include "outputs.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace vertexpipe::io {
namespace {

struct Column {
  std::string name;
  const std::vector<float>* values;
};

std::vector<Column> columns(const SceneDesc& scene, const meshdata::OutputData& outputs) {
  static const char* const kPosition[] = {"px", "py", "pz"};
  static const char* const kClip[] = {"cx", "cy", "cz", "cw"};
  static const char* const kNormal[] = {"nx", "ny", "nz"};
  static const char* const kTexcoord[] = {"s", "t", "r", "q"};
  static const char* const kTangent[] = {"tx", "ty", "tz", "tw"};
  static const char* const kBitangent[] = {"bx", "by", "bz"};
  std::vector<Column> list;
  const auto add = [&](uint32_t bit, const char* const* names, const std::vector<float>* values,
                       size_t count) {
    if ((scene.outputs & bit) == 0) return;
    for (size_t c = 0; c < count; ++c) list.push_back({names[c], &values[c]});
  };
  add(kOutputPosition, kPosition, outputs.position, 3);
  add(kOutputClip, kClip, outputs.clip, 4);
  add(kOutputNormal, kNormal, outputs.normal, 3);
  add(kOutputTexcoord, kTexcoord, outputs.texcoord, std::min<size_t>(scene.texcoord_count, 4));
  add(kOutputTangent, kTangent, outputs.tangent, 4);
  add(kOutputBitangent, kBitangent, outputs.bitangent, 3);
  return list;
}

}  // namespace

bool parseOutputFormat(const std::string& name, OutputFormat* out) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "csv") {
    *out = OutputFormat::kCsv;
  } else if (lower == "ply") {
    *out = OutputFormat::kPly;
  } else {
    return false;
  }
  return true;
}

std::vector<std::string> outputColumns(const SceneDesc& scene) {
  const meshdata::OutputData empty;
  std::vector<std::string> names;
  for (const Column& c : columns(scene, empty)) names.push_back(c.name);
  return names;
}

Result writeOutputs(const SceneDesc& scene, const meshdata::OutputData& outputs,
                    size_t vertex_count, OutputFormat format, std::ostream& out) {
  const std::vector<Column> list = columns(scene, outputs);
  for (const Column& c : list)
    if (c.values->size() < vertex_count)
      return Result::failure("output column " + c.name + " holds " +
                             std::to_string(c.values->size()) + " values, " +
                             std::to_string(vertex_count) + " needed");
  if (format == OutputFormat::kCsv) {
    out << "index";
    for (const Column& c : list) out << ',' << c.name;
    out << '\n';
    char buffer[32];
    for (size_t i = 0; i < vertex_count; ++i) {
      out << i;
      for (const Column& c : list) {
        // 9 significant digits: enough for every float to read back as itself.
        std::snprintf(buffer, sizeof(buffer), ",%.9g", static_cast<double>((*c.values)[i]));
        out << buffer;
      }
      out << '\n';
    }
  } else {
    out << "ply\nformat binary_little_endian 1.0\ncomment vertexpipe run outputs\n"
        << "element vertex " << vertex_count << '\n';
    for (const Column& c : list) out << "property float " << c.name << '\n';
    out << "end_header\n";
    std::vector<char> row(list.size() * 4);
    for (size_t i = 0; i < vertex_count; ++i) {
      for (size_t c = 0; c < list.size(); ++c) {
        const float v = (*list[c].values)[i];
        // The PLY is little-endian by its header; so is every machine vertexpipe builds for
        // (x86-64), so the bytes are copied as they are.
        std::memcpy(row.data() + 4 * c, &v, 4);
      }
      out.write(row.data(), static_cast<std::streamsize>(row.size()));
    }
  }
  if (!out) return Result::failure("write error");
  return Result::success();
}

Result writeOutputsFile(const SceneDesc& scene, const meshdata::OutputData& outputs,
                        size_t vertex_count, OutputFormat format, const std::string& path) {
  std::ofstream file(path, std::ios::binary);
  if (!file) return Result::failure(path + ": cannot create the file");
  if (Result r = writeOutputs(scene, outputs, vertex_count, format, file); !r)
    return Result::failure(path + ": " + r.error);
  file.close();
  if (!file) return Result::failure(path + ": write error");
  return Result::success();
}

}  // namespace vertexpipe::io
