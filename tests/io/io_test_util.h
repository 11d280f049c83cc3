// SPDX-License-Identifier: MIT
// Helpers of the io tests: a per-test work directory in the build tree, file I/O, and checks a
// loaded mesh must pass whatever its format.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "meshdata.h"

namespace vertexpipe::io::test {

// A fresh directory per test: <build>/tests/io/work/<suite>.<test>.
inline std::string workDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(VERTEXPIPE_IO_WORK_DIR) /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline std::vector<char> readBytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

inline void writeBytes(const std::string& path, const void* data, size_t size) {
  std::ofstream file(path, std::ios::binary);
  file.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}

inline void writeText(const std::string& path, const std::string& text) {
  writeBytes(path, text.data(), text.size());
}

// Streams of one length, triangle indices inside the mesh, unit normals, weights summing to 1.
inline void expectConsistent(const meshdata::MeshData& m) {
  const size_t n = m.vertexCount();
  ASSERT_GT(n, 0u);
  for (int c = 0; c < 3; ++c) {
    ASSERT_EQ(m.position[c].size(), n);
    ASSERT_EQ(m.normal[c].size(), n);
  }
  ASSERT_EQ(m.triangles.size() % 3, 0u);
  for (const uint32_t i : m.triangles) ASSERT_LT(i, n);
  for (size_t i = 0; i < n; ++i) {
    const double len = std::sqrt(double(m.normal[0][i]) * m.normal[0][i] +
                                 double(m.normal[1][i]) * m.normal[1][i] +
                                 double(m.normal[2][i]) * m.normal[2][i]);
    ASSERT_NEAR(len, 1.0, 1e-4) << "vertex " << i;
  }
  ASSERT_LE(m.influences, kMaxInfluences);
  if (m.influences == 0) return;
  ASSERT_EQ(m.palette.size(), m.bone_count);
  for (size_t i = 0; i < n; ++i) {
    double sum = 0.0;
    for (uint32_t j = 0; j < m.influences; ++j) {
      ASSERT_LT(m.index_u16[j][i], m.bone_count);
      ASSERT_GE(m.weight[j][i], 0.0f);
      sum += m.weight[j][i];
    }
    ASSERT_NEAR(sum, 1.0, 1e-5) << "vertex " << i;
  }
}

}  // namespace vertexpipe::io::test
