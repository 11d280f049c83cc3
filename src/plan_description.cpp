// SPDX-License-Identifier: MIT
// Plan::describe()'s text (plan_description.h).
#include "plan_description.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>

namespace vertexpipe::detail {
namespace {

using kernels::NormalSource;

const char* normalMatrixName(NormalMatrixMode m) {
  return m == NormalMatrixMode::kBoneMatrix ? "bone-matrix" : "inverse-transpose";
}
const char* viewerName(Viewer v) { return v == Viewer::kOrthogonal ? "orthogonal" : "local"; }
const char* handednessName(Handedness h) { return h == Handedness::kRight ? "right" : "left"; }

// Appends printf-style text to a fixed buffer; truncates rather than overflows.
class LineWriter {
 public:
  LineWriter(char* buffer, size_t capacity) : buffer_(buffer), capacity_(capacity) {
    buffer_[0] = '\0';
  }
#if defined(__GNUC__)
  __attribute__((format(printf, 2, 3)))
#endif
  void
  append(const char* format, ...) {
    if (length_ + 1 >= capacity_) return;
    va_list args;
    va_start(args, format);
    const int n = std::vsnprintf(buffer_ + length_, capacity_ - length_, format, args);
    va_end(args);
    if (n > 0) length_ = std::min(capacity_ - 1, length_ + static_cast<size_t>(n));
  }

 private:
  char* buffer_;
  size_t capacity_;
  size_t length_ = 0;
};

}  // namespace

void describePlan(const SceneDesc& s, Isa isa, const StageKey& k, char* buffer, size_t capacity) {
  LineWriter line(buffer, capacity);
  const auto canonical = static_cast<Precision>(k.precision);
  line.append("%s %s", isaName(isa), precisionName(canonical));
  if (canonical != s.precision) {
    line.append(" (%s requested; no stage needs a root)", precisionName(s.precision));
  }
  line.append(":");
  if (k.morph_positions || k.morph_normals || k.morph_tangents) {
    line.append(" morph(%u %s,%s%s%s%s)", s.morph.targets,
                s.morph.form == MorphForm::kSparse ? "sparse" : "dense",
                k.morph_positions ? "P" : "", k.morph_normals ? "N" : "",
                k.morph_tangents ? "T" : "", s.morph.renormalize ? "+renormalize" : "");
  }
  if (s.influences == 0) {
    line.append(" no-skin(world)");
  } else {
    line.append(
        " skin%u(%s,%s,%u bones)", s.influences, s.index_type == IndexType::kU16 ? "u16" : "u8",
        s.weight_mode == WeightMode::kImplicitLast ? "implicit-last" : "explicit", s.bone_count);
  }
  if (k.normal_source == NormalSource::kNone) {
    line.append(" no-normal");
  } else {
    line.append(" normal(%s)%s", normalMatrixName(s.normal_matrix),
                k.normalize ? "+normalize" : "");
  }
  switch (s.texgen) {
    case TexGen::kNone:
      line.append(" no-texgen");
      break;
    case TexGen::kPassThrough:
      line.append(" texgen(pass-through)");
      break;
    case TexGen::kCameraSpaceNormal:
      line.append(" texgen(camera-normal)");
      break;
    case TexGen::kCameraSpacePosition:
      line.append(" texgen(camera-position)");
      break;
    case TexGen::kReflection:
      line.append(" texgen(reflect,%s,%s)", viewerName(s.viewer), handednessName(s.handedness));
      break;
    case TexGen::kSphereMap:
      line.append(" texgen(reflect,%s,%s)+sphere-map", viewerName(s.viewer),
                  handednessName(s.handedness));
      break;
  }
  if (s.texgen != TexGen::kNone) {
    line.append(" texmatrix(%u%s%s)", s.texcoord_count, s.projected ? ",projected" : "",
                s.divide_per_vertex ? ",divide-per-vertex" : "");
  }
  if ((s.outputs & kOutputClip) != 0) line.append(" clip");
  if (k.bounds) line.append(" bounds(camera)");
  if (k.tangent) {
    line.append(" tangent(%s%s%s)%s",
                s.tangent_sign == TangentSign::kFlipWhenMirrored ? "flip-mirrored" : "copy-w",
                k.orthogonalize_tangent ? ",orthogonalize" : "",
                k.normalize_tangent ? ",normalize" : "", k.bitangent ? "+bitangent" : "");
  }
  line.append(" out:");
  const char* separator = "";
  const struct {
    uint32_t bit;
    const char* name;
  } kOutputs[] = {{kOutputPosition, "position"}, {kOutputClip, "clip"},
                  {kOutputNormal, "normal"},     {kOutputTexcoord, "texcoord"},
                  {kOutputTangent, "tangent"},   {kOutputBitangent, "bitangent"}};
  for (const auto& o : kOutputs) {
    if ((s.outputs & o.bit) != 0) {
      line.append("%s%s", separator, o.name);
      separator = ",";
    }
  }
}

}  // namespace vertexpipe::detail
