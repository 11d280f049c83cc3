// SPDX-License-Identifier: MIT
// An 8-bit RGB image and its PNG writer (libpng), for the accuracy tool's error maps.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vertexpipe::accuracy_tool {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

class RgbImage {
 public:
  RgbImage(int width, int height, Rgb fill);
  int width() const { return width_; }
  int height() const { return height_; }
  Rgb& at(int x, int y) { return pixels_[static_cast<size_t>(y) * width_ + x]; }
  // Writes the image as an 8-bit RGB PNG; returns false (with `error` set) on failure.
  bool writePng(const std::string& path, std::string* error) const;

 private:
  int width_, height_;
  std::vector<Rgb> pixels_;
};

// A perceptually ordered colour ramp (dark blue -> green -> yellow, after viridis) for
// x in [0, 1]; x outside is clamped.
Rgb rampColour(double x);

}  // namespace vertexpipe::accuracy_tool
