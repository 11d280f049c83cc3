// SPDX-License-Identifier: MIT
// libpng reports errors by longjmp back to a setjmp in this file; GCC 12 at -O1 then warns
// (-Wclobbered) about std::string internals inlined from <string>, which are not live across
// the jump. The pragma precedes the includes because the warning points into them.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wclobbered"
#endif
#include "render_image.h"

#include <png.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include <glm/geometric.hpp>

namespace vertexpipe::render {

Image::Image(int w, int h, uint32_t fill_rgba)
    : width(w), height(h), rgba(static_cast<size_t>(w) * h * 4) {
  for (size_t i = 0; i < rgba.size(); i += 4)
    for (int c = 0; c < 4; ++c) rgba[i + c] = static_cast<uint8_t>(fill_rgba >> (24 - 8 * c));
}

// libpng's simplified API: no setjmp/longjmp, errors come back in png_image::message.
bool writePng(const std::string& path, const Image& image, std::string* error) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGBA;
  if (!png_image_write_to_file(&png, path.c_str(), 0, image.rgba.data(), 0, nullptr)) {
    *error = path + ": cannot write PNG: " + png.message;
    return false;
  }
  return true;
}

bool readPng(const std::string& path, Image* image, std::string* error) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    *error = path + ": cannot read PNG: " + png.message;
    return false;
  }
  png.format = PNG_FORMAT_RGBA;
  Image result(static_cast<int>(png.width), static_cast<int>(png.height));
  if (!png_image_finish_read(&png, nullptr, result.rgba.data(), 0, nullptr)) {
    *error = path + ": cannot decode PNG: " + png.message;
    png_image_free(&png);
    return false;
  }
  *image = std::move(result);
  return true;
}

glm::vec3 environment(glm::vec3 d) {
  d = glm::normalize(d);
  const glm::vec3 horizon(0.83f, 0.87f, 0.93f);
  glm::vec3 colour;
  if (d.y >= 0.0f) {
    const glm::vec3 zenith(0.10f, 0.28f, 0.70f);
    colour = glm::mix(horizon, zenith, std::sqrt(d.y));
    // Behind and above the viewer, so mirrors facing the camera show it.
    const glm::vec3 sun = glm::normalize(glm::vec3(-0.45f, 0.55f, 0.70f));
    const float c = glm::dot(d, sun);
    colour += glm::vec3(1.0f, 0.75f, 0.45f) * (0.6f * std::pow(std::max(c, 0.0f), 200.0f));
    if (c > 0.9990f) colour = glm::vec3(1.0f, 0.97f, 0.85f);
  } else {
    // The floor plane y = -1: unit squares, fading into haze with distance.
    const float distance = 1.0f / -d.y;
    const glm::vec3 p = d * distance;
    const bool odd =
        ((static_cast<int>(std::floor(p.x)) + static_cast<int>(std::floor(p.z))) & 1) != 0;
    const glm::vec3 tile = odd ? glm::vec3(0.78f, 0.10f, 0.07f) : glm::vec3(0.93f, 0.92f, 0.88f);
    const float haze = 1.0f - std::exp(-distance / 14.0f);
    colour = glm::mix(tile, horizon * 0.9f, haze);
  }
  return glm::clamp(colour, glm::vec3(0.0f), glm::vec3(1.0f));
}

Image makeEnvironmentSphereMap(int size) {
  constexpr int kSamples = 4;
  Image map(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      glm::vec3 sum(0.0f);
      for (int j = 0; j < kSamples; ++j) {
        for (int i = 0; i < kSamples; ++i) {
          // Picture position in [-1, 1]^2 with +y up: the mirror ball's normal (nx, ny, nz).
          float nx = 2.0f * (x + (i + 0.5f) / kSamples) / size - 1.0f;
          float ny = 1.0f - 2.0f * (y + (j + 0.5f) / kSamples) / size;
          const float r2 = nx * nx + ny * ny;
          if (r2 > 1.0f) {
            nx /= std::sqrt(r2);
            ny /= std::sqrt(r2);
          }
          const float nz = std::sqrt(std::max(0.0f, 1.0f - nx * nx - ny * ny));
          // reflect((0,0,-1), n): the inverse of the right-handed sphere-map formula.
          sum += environment(glm::vec3(2.0f * nz * nx, 2.0f * nz * ny, 2.0f * nz * nz - 1.0f));
        }
      }
      const glm::vec3 colour = sum / float(kSamples * kSamples);
      uint8_t* p = map.pixel(x, y);
      for (int c = 0; c < 3; ++c) p[c] = static_cast<uint8_t>(std::lround(colour[c] * 255.0f));
      p[3] = 255;
    }
  }
  return map;
}

Image downsample(const Image& image, int factor) {
  Image out(image.width / factor, image.height / factor);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      for (int c = 0; c < 4; ++c) {
        int sum = 0;
        for (int j = 0; j < factor; ++j)
          for (int i = 0; i < factor; ++i) sum += image.pixel(x * factor + i, y * factor + j)[c];
        out.pixel(x, y)[c] = static_cast<uint8_t>((sum + factor * factor / 2) / (factor * factor));
      }
    }
  }
  return out;
}

DifferenceStats difference(const Image& a, const Image& b, int tolerance, Image* diff,
                           int amplify) {
  DifferenceStats stats;
  stats.tolerance = tolerance;
  *diff = Image(a.width, a.height, 0x000000ffu);
  uint64_t sum = 0;
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      const uint8_t* pa = a.pixel(x, y);
      const uint8_t* pb = b.pixel(x, y);
      if (pa[3] == 0 && pb[3] == 0) continue;
      ++stats.covered_pixels;
      int largest = 0;
      for (int c = 0; c < 3; ++c) {
        const int d = std::abs(pa[c] - pb[c]);
        largest = std::max(largest, d);
        sum += static_cast<uint64_t>(d);
      }
      stats.max = std::max(stats.max, largest);
      if (largest > tolerance) ++stats.differing_pixels;
      // Covered pixels show dark grey, so the outline stays visible where nothing differs.
      const auto level = static_cast<uint8_t>(std::min(255, 40 + largest * amplify));
      uint8_t* pd = diff->pixel(x, y);
      pd[0] = pd[1] = pd[2] = level;
    }
  }
  if (stats.covered_pixels > 0)
    stats.mean = static_cast<double>(sum) / (3.0 * stats.covered_pixels);
  return stats;
}

size_t coveredPixels(const Image& image) {
  size_t n = 0;
  for (size_t i = 3; i < image.rgba.size(); i += 4) n += image.rgba[i] > 0 ? 1 : 0;
  return n;
}

namespace {

struct Glyph {
  char c;
  uint8_t rows[7];  // 5 bits per row, the most significant is the leftmost pixel
};

constexpr Glyph kFont[] = {
    {'A', {0x0e, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11}},
    {'B', {0x1e, 0x11, 0x11, 0x1e, 0x11, 0x11, 0x1e}},
    {'C', {0x0e, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0e}},
    {'D', {0x1e, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1e}},
    {'E', {0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x1f}},
    {'F', {0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x10}},
    {'G', {0x0e, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0f}},
    {'H', {0x11, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11}},
    {'I', {0x0e, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0e}},
    {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0c}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1f}},
    {'M', {0x11, 0x1b, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0e, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0e}},
    {'P', {0x1e, 0x11, 0x11, 0x1e, 0x10, 0x10, 0x10}},
    {'Q', {0x0e, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0d}},
    {'R', {0x1e, 0x11, 0x11, 0x1e, 0x14, 0x12, 0x11}},
    {'S', {0x0f, 0x10, 0x10, 0x0e, 0x01, 0x01, 0x1e}},
    {'T', {0x1f, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0e}},
    {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0a, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0a}},
    {'X', {0x11, 0x11, 0x0a, 0x04, 0x0a, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0a, 0x04, 0x04, 0x04}},
    {'Z', {0x1f, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1f}},
    {'0', {0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e}},
    {'1', {0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e}},
    {'2', {0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f}},
    {'3', {0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e}},
    {'4', {0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02}},
    {'5', {0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e}},
    {'6', {0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e}},
    {'7', {0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e}},
    {'9', {0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c}},
    {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1f}},
    {'-', {0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00}},
    {'/', {0x01, 0x01, 0x02, 0x04, 0x08, 0x10, 0x10}},
    {'|', {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'=', {0x00, 0x00, 0x1f, 0x00, 0x1f, 0x00, 0x00}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'x', {0x00, 0x00, 0x11, 0x0a, 0x04, 0x0a, 0x11}},
};

const Glyph* findGlyph(char c) {
  for (const Glyph& g : kFont)
    if (g.c == c) return &g;
  return nullptr;  // space and anything unknown draw nothing
}

constexpr int kLabelScale = 2;
constexpr int kLabelPadding = 4;

}  // namespace

void drawText(Image* image, int x, int y, const std::string& text, int scale, uint32_t rgba) {
  for (size_t k = 0; k < text.size(); ++k) {
    const char c = text[k] == 'x' ? 'x' : static_cast<char>(std::toupper(text[k]));
    const Glyph* glyph = findGlyph(c);
    if (!glyph) continue;
    const int left = x + static_cast<int>(k) * 6 * scale;
    for (int row = 0; row < 7; ++row) {
      for (int col = 0; col < 5; ++col) {
        if (!(glyph->rows[row] & (0x10 >> col))) continue;
        for (int j = 0; j < scale; ++j) {
          for (int i = 0; i < scale; ++i) {
            const int px = left + col * scale + i, py = y + row * scale + j;
            if (px < 0 || py < 0 || px >= image->width || py >= image->height) continue;
            uint8_t* p = image->pixel(px, py);
            for (int ch = 0; ch < 4; ++ch) p[ch] = static_cast<uint8_t>(rgba >> (24 - 8 * ch));
          }
        }
      }
    }
  }
}

Image sideBySide(const std::vector<Image>& panels, const std::vector<std::string>& labels,
                 int gap) {
  const int label_height = 7 * kLabelScale + 2 * kLabelPadding;
  int width = gap, height = 0;
  for (const Image& p : panels) {
    width += p.width + gap;
    height = std::max(height, p.height);
  }
  Image out(width, height + label_height + gap, 0x181818ffu);
  int left = gap;
  for (size_t k = 0; k < panels.size(); ++k) {
    const Image& p = panels[k];
    if (k < labels.size()) {
      // Narrow panels get the small font rather than labels running into each other.
      const int fitting =
          static_cast<int>(labels[k].size()) * 6 * kLabelScale <= p.width ? kLabelScale : 1;
      drawText(&out, left, kLabelPadding, labels[k], fitting, 0xf0f0f0ffu);
    }
    for (int y = 0; y < p.height; ++y) {
      uint8_t* dst = out.pixel(left, label_height + y);
      std::memcpy(dst, p.pixel(0, y), static_cast<size_t>(p.width) * 4);
      for (int x = 0; x < p.width; ++x) dst[x * 4 + 3] = 255;
    }
    left += p.width + gap;
  }
  return out;
}

}  // namespace vertexpipe::render
