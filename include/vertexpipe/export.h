// SPDX-License-Identifier: MIT
// VERTEXPIPE_API marks the symbols a shared build exports. The library is static by default;
// the CMake option VERTEXPIPE_SHARED builds it shared with hidden visibility, and the exported
// target then defines VERTEXPIPE_SHARED for consumers, so no consumer sets a flag by hand.
#pragma once

#if defined(VERTEXPIPE_SHARED)
#if defined(_WIN32)
#if defined(VERTEXPIPE_BUILDING)
#define VERTEXPIPE_API __declspec(dllexport)
#else
#define VERTEXPIPE_API __declspec(dllimport)
#endif
#else
#define VERTEXPIPE_API __attribute__((visibility("default")))
#endif
#else
#define VERTEXPIPE_API
#endif
