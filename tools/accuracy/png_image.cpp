// SPDX-License-Identifier: MIT
// libpng reports errors by longjmp back to a setjmp in this file; GCC 12 at -O1 then warns
// (-Wclobbered) about std::string internals inlined from <string>, which are not live across
// the jump. The pragma precedes the includes because the warning points into them.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wclobbered"
#endif
#include "png_image.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <png.h>

namespace vertexpipe::accuracy_tool {

RgbImage::RgbImage(int width, int height, Rgb fill)
    : width_(width), height_(height), pixels_(static_cast<size_t>(width) * height, fill) {}

bool RgbImage::writePng(const std::string& path, std::string* error) const {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    *error = "libpng: out of memory";
    return false;
  }
  // libpng reports errors by longjmp; nothing with a destructor lives in this frame past here.
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    *error = path + ": libpng failed to write the image";
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width_), static_cast<png_uint_32>(height_), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  static_assert(sizeof(Rgb) == 3, "rows are written straight from the pixel array");
  for (int y = 0; y < height_; ++y) {
    const Rgb* row = &pixels_[static_cast<size_t>(y) * width_];
    png_write_row(png, reinterpret_cast<png_const_bytep>(row));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(file) != 0) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

Rgb rampColour(double x) {
  // Five anchors of the viridis ramp, interpolated linearly.
  static const double kAnchors[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  x = std::clamp(x, 0.0, 1.0) * 4.0;
  const int i = std::min(static_cast<int>(x), 3);
  const double f = x - i;
  auto channel = [&](int c) {
    return static_cast<uint8_t>(kAnchors[i][c] + f * (kAnchors[i + 1][c] - kAnchors[i][c]) + 0.5);
  };
  return {channel(0), channel(1), channel(2)};
}

}  // namespace vertexpipe::accuracy_tool
