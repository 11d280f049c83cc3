// SPDX-License-Identifier: MIT
#include "metrics.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>

namespace vertexpipe::metrics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxComponents = 4;

// Collects one error per vertex, then reduces them. The percentile needs the whole set, so the
// errors are kept; nth_element keeps the reduction linear.
class Accumulator {
 public:
  explicit Accumulator(size_t count) { errors_.reserve(count); }

  void add(double error) { errors_.push_back(error); }

  ErrorStats finish() {
    ErrorStats s;
    s.count = errors_.size();
    if (errors_.empty()) return s;
    double sum = 0.0;
    size_t finite = 0;
    for (size_t i = 0; i < errors_.size(); ++i) {
      const double e = errors_[i];
      if (std::isinf(e)) {
        ++s.non_finite;
      } else {
        sum += e;
        ++finite;
      }
      if (s.worst_vertex == SIZE_MAX || e > s.max) {
        s.max = e;
        s.worst_vertex = i;
      }
    }
    s.mean = finite > 0 ? sum / static_cast<double>(finite) : 0.0;
    // Nearest rank: the smallest error that at least 99.9% of the vertices do not exceed.
    const size_t n = errors_.size();
    const size_t rank = static_cast<size_t>(std::ceil(0.999 * static_cast<double>(n)));
    const size_t index = std::min(n, std::max<size_t>(rank, 1)) - 1;
    std::nth_element(errors_.begin(), errors_.begin() + static_cast<std::ptrdiff_t>(index),
                     errors_.end());
    s.p999 = errors_[index];
    return s;
  }

 private:
  std::vector<double> errors_;
};

// got - ref for one component, with the agreement rule for non-finite values: 0 when both are
// the same non-finite value (both NaN, or the same infinity), +Inf when only one side is
// non-finite or they are different non-finite values.
double componentDifference(float got, double ref) {
  const bool got_finite = std::isfinite(got), ref_finite = std::isfinite(ref);
  if (got_finite && ref_finite) return static_cast<double>(got) - ref;
  if (std::isnan(got) && std::isnan(ref)) return 0.0;
  if (!got_finite && !ref_finite && static_cast<double>(got) == ref) return 0.0;
  return kInf;
}

// The spacing of floats at magnitude x (x >= 0): 2^(exponent - 23), never below the denormal
// spacing 2^-149, and the largest float spacing above FLT_MAX.
double floatUlpAt(double x) {
  if (!(x <= FLT_MAX)) return std::ldexp(1.0, 104);
  if (x < FLT_MIN) return std::ldexp(1.0, -149);
  int exponent = 0;
  std::frexp(x, &exponent);  // x = m * 2^exponent, m in [0.5, 1)
  return std::ldexp(1.0, exponent - 24);
}

// Per-vertex differences shared by every measure: the difference vector, the reference
// magnitude over its finite components, and whether anything was non-finite.
struct VertexDiff {
  double diff[kMaxComponents] = {};
  double ref[kMaxComponents] = {};
  bool non_finite = false;
  int components = 0;

  double diffNorm() const {
    double s = 0.0;
    for (int c = 0; c < components; ++c) s += diff[c] * diff[c];
    return std::sqrt(s);
  }
  double refNorm() const {
    double s = 0.0;
    for (int c = 0; c < components; ++c) s += ref[c] * ref[c];
    return std::sqrt(s);
  }
  double ulps() const {
    if (non_finite) return kInf;
    double largest_diff = 0.0, largest_ref = 0.0;
    for (int c = 0; c < components; ++c) {
      largest_diff = std::max(largest_diff, std::fabs(diff[c]));
      largest_ref = std::max(largest_ref, std::fabs(ref[c]));
    }
    return largest_diff / floatUlpAt(largest_ref);
  }
};

VertexDiff vertexDiff(const float* const* got, const double* const* ref, int components, size_t i) {
  VertexDiff v;
  v.components = components;
  for (int c = 0; c < components; ++c) {
    const double d = componentDifference(got[c][i], ref[c][i]);
    if (std::isinf(d)) v.non_finite = true;
    v.diff[c] = std::isinf(d) ? 0.0 : d;
    // Agreeing non-finite components carry no magnitude.
    v.ref[c] = std::isfinite(ref[c][i]) ? ref[c][i] : 0.0;
  }
  return v;
}

int clampComponents(int components) { return std::clamp(components, 1, kMaxComponents); }

}  // namespace

ErrorStats ErrorStats::scaled(double factor) const {
  ErrorStats s = *this;
  s.max *= factor;
  s.p999 *= factor;
  s.mean *= factor;
  return s;
}

ErrorStats ErrorStats::merge(const ErrorStats& a, const ErrorStats& b) {
  if (a.count == 0) return b;
  if (b.count == 0) return a;
  ErrorStats s = a.max >= b.max ? a : b;
  s.p999 = std::max(a.p999, b.p999);
  const size_t finite_a = a.count - a.non_finite, finite_b = b.count - b.non_finite;
  const size_t finite = finite_a + finite_b;
  s.mean = finite > 0
               ? (a.mean * static_cast<double>(finite_a) + b.mean * static_cast<double>(finite_b)) /
                     static_cast<double>(finite)
               : 0.0;
  s.count = a.count + b.count;
  s.non_finite = a.non_finite + b.non_finite;
  return s;
}

PositionErrors comparePositions(const float* const* got, const double* const* ref, int components,
                                size_t count) {
  components = clampComponents(components);
  Accumulator relative(count), ulps(count);
  for (size_t i = 0; i < count; ++i) {
    const VertexDiff v = vertexDiff(got, ref, components, i);
    relative.add(v.non_finite ? kInf : v.diffNorm() / std::max(v.refNorm(), kTinyMagnitude));
    ulps.add(v.ulps());
  }
  return {relative.finish(), ulps.finish()};
}

DirectionErrors compareDirections(const float* const got[3], const double* const ref[3],
                                  size_t count) {
  Accumulator angle(count), length(count), ulps(count);
  for (size_t i = 0; i < count; ++i) {
    const VertexDiff v = vertexDiff(got, ref, 3, i);
    ulps.add(v.ulps());
    if (v.non_finite) {
      angle.add(kInf);
      length.add(kInf);
      continue;
    }
    double g[3], r[3];
    for (int c = 0; c < 3; ++c) {
      r[c] = v.ref[c];
      g[c] = std::isfinite(got[c][i]) ? static_cast<double>(got[c][i]) : 0.0;
    }
    const double g_len = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    const double r_len = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    if (r_len == 0.0) {
      angle.add(g_len == 0.0 ? 0.0 : kPi);
      length.add(g_len);
      continue;
    }
    if (g_len == 0.0) {
      angle.add(kPi);
      length.add(1.0);
      continue;
    }
    // atan2 of |g x r| and g.r stays accurate for tiny angles, where acos(g.r) loses half
    // the digits.
    const double cx = g[1] * r[2] - g[2] * r[1];
    const double cy = g[2] * r[0] - g[0] * r[2];
    const double cz = g[0] * r[1] - g[1] * r[0];
    const double dot = g[0] * r[0] + g[1] * r[1] + g[2] * r[2];
    angle.add(std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), dot));
    length.add(std::fabs(g_len - r_len) / r_len);
  }
  return {angle.finish(), length.finish(), ulps.finish()};
}

TexcoordErrors compareTexcoords(const float* const* got, const double* const* ref, int components,
                                size_t count) {
  components = clampComponents(components);
  const int uv_components = std::min(components, 2);
  Accumulator uv(count), ulps(count);
  for (size_t i = 0; i < count; ++i) {
    const VertexDiff v = vertexDiff(got, ref, components, i);
    ulps.add(v.ulps());
    if (v.non_finite) {
      uv.add(kInf);
      continue;
    }
    double s = 0.0;
    for (int c = 0; c < uv_components; ++c) s += v.diff[c] * v.diff[c];
    uv.add(std::sqrt(s));
  }
  return {uv.finish(), ulps.finish()};
}

OutputErrors compareOutputs(const SceneDesc& scene, const OutputStreams& got,
                            const reference::OutputBuffers<double>& ref, size_t count,
                            bool texcoord_as_direction) {
  OutputErrors e;
  auto pointers = [](const auto& streams, const auto& buffers, int n, const float** g,
                     const double** r) {
    for (int c = 0; c < n; ++c) {
      g[c] = streams[c].data;
      r[c] = buffers[c].data();
    }
  };
  const float* g[kMaxComponents] = {};
  const double* r[kMaxComponents] = {};
  if ((scene.outputs & kOutputPosition) != 0) {
    pointers(got.position, ref.position, 3, g, r);
    e.has_position = true;
    e.position = comparePositions(g, r, 3, count);
  }
  if ((scene.outputs & kOutputClip) != 0) {
    pointers(got.clip, ref.clip, 4, g, r);
    e.has_clip = true;
    e.clip = comparePositions(g, r, 4, count);
  }
  if ((scene.outputs & kOutputNormal) != 0) {
    pointers(got.normal, ref.normal, 3, g, r);
    e.has_normal = true;
    e.normal = compareDirections(g, r, count);
  }
  if ((scene.outputs & kOutputTexcoord) != 0 && scene.texgen != TexGen::kNone) {
    const int n = clampComponents(static_cast<int>(scene.texcoord_count));
    pointers(got.texcoord, ref.texcoord, n, g, r);
    e.has_texcoord = true;
    e.texcoord = compareTexcoords(g, r, n, count);
    if (texcoord_as_direction && n >= 3) {
      e.has_texcoord_direction = true;
      e.texcoord_direction = compareDirections(g, r, count);
    }
  }
  if ((scene.outputs & kOutputTangent) != 0) {
    pointers(got.tangent, ref.tangent, 4, g, r);
    e.has_tangent = true;
    e.tangent = compareDirections(g, r, count);
    for (size_t i = 0; i < count; ++i) {
      const double w = r[3][i], got_w = g[3][i];
      e.tangent_w_mismatches += !(got_w == w || (std::isnan(got_w) && std::isnan(w)));
    }
  }
  if ((scene.outputs & kOutputBitangent) != 0) {
    pointers(got.bitangent, ref.bitangent, 3, g, r);
    e.has_bitangent = true;
    e.bitangent = compareDirections(g, r, count);
  }
  return e;
}

uint32_t ulpDistance(float a, float b) {
  if (std::isnan(a) || std::isnan(b)) return UINT32_MAX;
  if (a == b) return 0;
  // Map the float bit patterns onto a monotonic unsigned line: negatives reversed below
  // positives, so the distance is the number of floats between them.
  auto ordered = [](float f) {
    uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return (u & 0x80000000u) != 0 ? 0x80000000u - (u & 0x7fffffffu) : 0x80000000u + u;
  };
  const uint32_t oa = ordered(a), ob = ordered(b);
  return oa > ob ? oa - ob : ob - oa;
}

}  // namespace vertexpipe::metrics
