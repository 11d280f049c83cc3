// SPDX-License-Identifier: MIT
// tinygltf's implementation, with the configuration of gltf_model.h.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// TINYGLTF_NO_FS leaves out the include its writer still needs.
#include <fstream>

#define TINYGLTF_IMPLEMENTATION
#include "gltf_model.h"
