// SPDX-License-Identifier: MIT
// Pose storage and palette preparation (pose.h), in double: the fold V * B and the normal
// matrix both lose less when rounded to float once at the end.
#include "pose.h"

#include <cfloat>
#include <cmath>
#include <cstring>
#include <new>

#include "pipeline.h"
#include "status_helpers.h"

namespace vertexpipe {

void Pose::Impl::release() {
  if (palette != nullptr) ::operator delete (palette, std::align_val_t{64});
  palette = nullptr;
  palette_floats = 0;
}

Pose::Pose() = default;
Pose::~Pose() { delete impl_; }
Pose::Pose(Pose&& other) noexcept : impl_(other.impl_) { other.impl_ = nullptr; }
Pose& Pose::operator=(Pose&& other) noexcept {
  if (this != &other) {
    delete impl_;
    impl_ = other.impl_;
    other.impl_ = nullptr;
  }
  return *this;
}
bool Pose::ready() const { return impl_ != nullptr && impl_->ready; }

namespace detail {
namespace {

using kernels::NormalSource;

struct Affine {
  double m[3][4];  // rows of the upper 3x4
};

Affine affineOf(const glm::mat4& a) {
  Affine r;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) r.m[row][col] = a[col][row];  // glm is m[column][row]
  }
  return r;
}

// a * b for affine matrices (implicit last row 0 0 0 1).
Affine multiply(const Affine& a, const Affine& b) {
  Affine r;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) {
      double s = col == 3 ? a.m[row][3] : 0.0;
      for (int k = 0; k < 3; ++k) s += a.m[row][k] * b.m[k][col];
      r.m[row][col] = s;
    }
  }
  return r;
}

// Writes one palette record: the 3x4 rows, then (with_normal_rows) the normal-matrix rows
// padded with a zero.
void writeRecord(const Affine& m, NormalMatrixMode mode, bool with_normal_rows, float* record) {
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) {
      record[row * 4 + col] = static_cast<float>(m.m[row][col]);
    }
  }
  if (!with_normal_rows) return;
  double n[3][3];
  if (mode == NormalMatrixMode::kBoneMatrix) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) n[r][c] = m.m[r][c];
    }
  } else {
    // The inverse transpose is cofactor / det. The cofactor matrix alone points the normals
    // the same way and stays finite when det is 0 or tiny (a bone scaled to zero), so it is
    // the fallback whenever the inverse is not representable in float.
    const auto& a = m.m;
    double cof[3][3];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
        cof[r][c] = a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1];
      }
    }
    const double det = a[0][0] * cof[0][0] + a[0][1] * cof[0][1] + a[0][2] * cof[0][2];
    bool use_cofactor = det == 0.0;
    for (int r = 0; r < 3 && !use_cofactor; ++r) {
      for (int c = 0; c < 3; ++c) {
        n[r][c] = cof[r][c] / det;
        if (std::fabs(n[r][c]) > static_cast<double>(FLT_MAX)) use_cofactor = true;
      }
    }
    if (use_cofactor) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) n[r][c] = cof[r][c];
      }
    }
  }
  float* nm = record + kernels::kNormalRowsOffset;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) nm[r * 4 + c] = static_cast<float>(n[r][c]);
    nm[r * 4 + 3] = 0.0f;
  }
}

void writeRows(const glm::mat4& m, float* rows) {
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) rows[row * 4 + col] = m[col][row];
  }
}

}  // namespace

PaletteLayout paletteLayout(const SceneDesc& scene, const StageKey& key) {
  PaletteLayout layout;
  layout.bone_count = scene.influences > 0 ? scene.bone_count : 0;
  layout.source = key.normal_source;
  if (key.normal_source != NormalSource::kNone) layout.mode = scene.normal_matrix;
  layout.morph_targets = scene.morph.targets;
  return layout;
}

// pose is unchanged.
Status reservePose(const PaletteLayout& layout, Pose::Impl** pose) {
  if (*pose == nullptr) {
    *pose = new (std::nothrow) Pose::Impl;
    if (*pose == nullptr) return fail(ErrorCode::kOutOfMemory, "pose", "cannot allocate the pose");
  }
  Pose::Impl& p = **pose;
  const size_t floats = layout.paletteFloats();
  if (floats > p.palette_floats) {
    auto* palette = static_cast<float*>(
        ::operator new (floats * sizeof(float), std::align_val_t{64}, std::nothrow));
    if (palette == nullptr) {
      return fail(ErrorCode::kOutOfMemory, "scene.bone_count",
                  "cannot allocate the palette storage", layout.bone_count);
    }
    // The records' padding is loaded by the wide lanes (and discarded): keep it defined.
    std::memset(palette, 0, floats * sizeof(float));
    p.release();
    p.palette = palette;
    p.palette_floats = floats;
  }
  return kOkStatus;
}

void fillPose(const FrameConstants& frame, const PaletteLayout& layout, Pose::Impl* pose) {
  Pose::Impl& p = *pose;
  const Affine view = affineOf(frame.view);
  kernels::FrameData& data = p.frame;
  const bool normal_rows = layout.source == NormalSource::kNormalMatrix;
  const int stride = layout.recordStride();
  for (size_t i = 0; i < frame.bone_count; ++i) {
    writeRecord(multiply(view, affineOf(frame.bones[i])), layout.mode, normal_rows,
                p.palette + i * stride);
  }
  writeRecord(multiply(view, affineOf(frame.world)), layout.mode, true, data.model_view);
  writeRows(frame.projection, data.projection);
  writeRows(frame.texture, data.texture);
  // Zero weights are dropped here, once per frame, so that they cost nothing per vertex.
  data.morph_count = 0;
  for (uint32_t k = 0; k < layout.morph_targets; ++k) {
    if (frame.morph_weights[k] == 0.0f) continue;
    data.morph_target[data.morph_count] = static_cast<uint8_t>(k);
    data.morph_weight[data.morph_count] = frame.morph_weights[k];
    ++data.morph_count;
  }
  data.palette = layout.bone_count > 0 ? p.palette : nullptr;
  data.bone_count = layout.bone_count;
  p.layout = layout;
  p.ready = true;
}

}  // namespace detail
}  // namespace vertexpipe
