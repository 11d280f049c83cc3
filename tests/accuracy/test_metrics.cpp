// SPDX-License-Identifier: MIT
// The metrics library on hand-made values: each measure scores what its definition says.
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "metrics.h"

namespace vertexpipe::metrics {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Metrics, PositionsAreRelativeToTheReferenceMagnitude) {
  const float gx[] = {1.0f, 100.0f, 0.0f}, gy[] = {0.0f, 0.0f, 1e-33f}, gz[] = {0, 0, 0};
  const double rx[] = {1.0, 101.0, 0.0}, ry[] = {0.0, 0.0, 0.0}, rz[] = {0, 0, 0};
  const float* got[] = {gx, gy, gz};
  const double* ref[] = {rx, ry, rz};
  const PositionErrors e = comparePositions(got, ref, 3, 3);
  EXPECT_EQ(e.relative.count, 3u);
  EXPECT_NEAR(e.relative.max, 1.0 / 101.0, 1e-12);
  EXPECT_EQ(e.relative.worst_vertex, 1u);
  EXPECT_EQ(e.relative.p999, e.relative.max);  // fewer than 1000 samples: the max
  // Ulps are counted at the reference's magnitude: near 0 the spacing is the denormal one, so
  // 1e-33 against an exact 0 is a huge count.
  EXPECT_EQ(e.ulps.worst_vertex, 2u);
  // |got - ref| = 1 where floats near 101 are 2^-17 apart.
  const PositionErrors first_two = comparePositions(got, ref, 3, 2);
  EXPECT_DOUBLE_EQ(first_two.ulps.max, 131072.0);
  EXPECT_EQ(first_two.ulps.non_finite, 0u);
}

TEST(Metrics, DirectionsScoreAngleAndLength) {
  const float gx[] = {1.0f, 0.0f, 0.0f, 0.0f}, gy[] = {0.0f, 1.001f, 0.0f, 0.0f},
              gz[] = {0.0f, 0.001f, 0.0f, 1.0f};
  const double rx[] = {1.0, 0.0, 0.0, 0.0}, ry[] = {0.0, 1.0, 0.0, 0.0},
               rz[] = {0.0, 0.0, 0.0, 0.0};
  const float* got[] = {gx, gy, gz};
  const double* ref[] = {rx, ry, rz};
  const DirectionErrors e = compareDirections(got, ref, 3);
  EXPECT_NEAR(e.angle.max, std::atan2(double{0.001f}, double{1.001f}), 1e-12);
  EXPECT_NEAR(e.length.max, std::hypot(double{1.001f}, double{0.001f}) - 1.0, 1e-12);
  EXPECT_EQ(e.angle.worst_vertex, 1u);
  // Both zero: agreement. A non-zero got against a zero reference: angle pi.
  const DirectionErrors z = compareDirections(got, ref, 4);
  EXPECT_DOUBLE_EQ(z.angle.max, kPi);
  EXPECT_EQ(z.angle.worst_vertex, 3u);
}

TEST(Metrics, NonFiniteValuesAgreeOnlyWithThemselves) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const float gu[] = {nan, inf, 0.5f, nan}, gv[] = {0.5f, 0.5f, 0.5f, 0.5f};
  const double ru[] = {std::nan(""), double{inf}, 0.5, 0.5}, rv[] = {0.5, 0.5, 0.5, 0.5};
  const float* got[] = {gu, gv};
  const double* ref[] = {ru, rv};
  const TexcoordErrors e = compareTexcoords(got, ref, 2, 4);
  EXPECT_EQ(e.uv.non_finite, 1u);
  EXPECT_EQ(e.uv.worst_vertex, 3u);
  EXPECT_TRUE(std::isinf(e.uv.max));
  EXPECT_EQ(e.uv.mean, 0.0);
}

TEST(Metrics, TexelsScaleUvAndThePercentileIgnoresTheTail) {
  std::vector<float> gu(2000, 0.25f), gv(2000, 0.75f);
  std::vector<double> ru(2000, 0.25), rv(2000, 0.75);
  gu[7] = 0.25f + 1.0f / 1024.0f;  // one vertex one texel off on a 1024 map
  const float* got[] = {gu.data(), gv.data()};
  const double* ref[] = {ru.data(), rv.data()};
  const TexcoordErrors e = compareTexcoords(got, ref, 2, gu.size());
  EXPECT_NEAR(e.texels(kSmallMapTexels).max, 1.0, 1e-9);
  EXPECT_NEAR(e.texels(kLargeMapTexels).max, 2.0, 1e-9);
  EXPECT_EQ(e.uv.p999, 0.0);  // 1 outlier in 2000 is above the 99.9th percentile
  EXPECT_EQ(e.uv.worst_vertex, 7u);
}

TEST(Metrics, UlpDistance) {
  EXPECT_EQ(ulpDistance(1.0f, 1.0f), 0u);
  EXPECT_EQ(ulpDistance(0.0f, -0.0f), 0u);
  EXPECT_EQ(ulpDistance(1.0f, std::nextafter(1.0f, 2.0f)), 1u);
  EXPECT_EQ(ulpDistance(-1e-45f, 1e-45f), 2u);
  EXPECT_EQ(ulpDistance(std::nanf(""), 1.0f), UINT32_MAX);
}

}  // namespace
}  // namespace vertexpipe::metrics
