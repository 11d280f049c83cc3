// SPDX-License-Identifier: MIT
// Images for `vertexpipe render`: RGBA8 pictures, PNG files (libpng), the procedural environment
// sphere map, panels side by side with labels, and the difference of two renders.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace vertexpipe::render {

// 8-bit RGBA, row 0 at the top (as in a PNG file), rows packed.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;

  Image() = default;
  Image(int w, int h, uint32_t fill_rgba = 0);
  uint8_t* pixel(int x, int y) { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
  const uint8_t* pixel(int x, int y) const {
    return &rgba[(static_cast<size_t>(y) * width + x) * 4];
  }
};

// Both return false and fill *error with "<path>: <reason>" on failure.
bool writePng(const std::string& path, const Image& image, std::string* error);
bool readPng(const std::string& path, Image* image, std::string* error);

// The procedural environment, as seen in direction `d` of a right-handed camera space (+y up,
// the camera looks down -z): a sky darkening towards the zenith with a sun behind and above
// the viewer's left shoulder, a haze band at the horizon, and a red and white checker floor
// one unit below the eye. Linear RGB in [0, 1].
glm::vec3 environment(glm::vec3 d);

// The sphere map of environment(): the picture a mirror ball shows an orthographic camera,
// `size` x `size`, +y up in the picture (row 0 is the top). Texel (x, y) holds the environment
// in the direction R with sphere-map coordinates s = (x + 1/2) / size and, right-handed,
// t = 1 - (y + 1/2) / size. Outside the disc it holds the rim's colour, so filtering at the
// silhouette does not bleed black. Each texel averages 4 x 4 samples.
Image makeEnvironmentSphereMap(int size);

// A down-scaled copy: each output pixel is the mean of a factor x factor block.
Image downsample(const Image& image, int factor);

// Per-pixel absolute difference of two same-sized images (RGB; alpha 255), and its statistics
// over the pixels where either image is covered (alpha > 0).
struct DifferenceStats {
  int max = 0;                  // largest channel difference, 0..255
  double mean = 0.0;            // mean channel difference over covered pixels
  size_t covered_pixels = 0;    // pixels covered in either image
  size_t differing_pixels = 0;  // covered pixels with any channel difference > tolerance
  int tolerance = 0;
};
DifferenceStats difference(const Image& a, const Image& b, int tolerance, Image* diff, int amplify);

// Number of pixels with alpha > 0.
size_t coveredPixels(const Image& image);

// Places `panels` left to right with a `gap` pixel gutter and a label strip above each one.
// Labels use a built-in 5x7 font: upper-case letters, digits, space and _ - / | = . ( ) x.
Image sideBySide(const std::vector<Image>& panels, const std::vector<std::string>& labels, int gap);

// Writes `text` at (x, y) (top-left) in `rgba`, each font pixel drawn as scale x scale.
void drawText(Image* image, int x, int y, const std::string& text, int scale, uint32_t rgba);

}  // namespace vertexpipe::render
