// SPDX-License-Identifier: MIT
// tinygltf, configured once for every file that includes it: no image decoding or writing (the
// tool reads geometry only; images are skipped by an image callback that keeps nothing) and no
// file system access of its own (every external buffer is read through the loader's callbacks,
// which refuse paths outside the glTF file's directory). The implementation is compiled here,
// tinygltf_implementation.cpp, so sanitizers and the fuzzers' coverage instrument it too.
#pragma once

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_FS
#include <tiny_gltf.h>
