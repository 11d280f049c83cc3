// SPDX-License-Identifier: MIT
// Names of error codes and precision modes, for logs and command lines.
#include <cctype>
#include <initializer_list>

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {

const char* errorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::kOk:
      return "ok";
    case ErrorCode::kNullStream:
      return "null-stream";
    case ErrorCode::kShortStream:
      return "short-stream";
    case ErrorCode::kUnexpectedStream:
      return "unexpected-stream";
    case ErrorCode::kAliasing:
      return "aliasing";
    case ErrorCode::kInvalidScene:
      return "invalid-scene";
    case ErrorCode::kInvalidFrame:
      return "invalid-frame";
    case ErrorCode::kInvalidRange:
      return "invalid-range";
    case ErrorCode::kSizeOverflow:
      return "size-overflow";
    case ErrorCode::kIsaUnavailable:
      return "isa-unavailable";
    case ErrorCode::kPlanNotReady:
      return "plan-not-ready";
    case ErrorCode::kOutOfMemory:
      return "out-of-memory";
    case ErrorCode::kInvalidStride:
      return "invalid-stride";
    case ErrorCode::kInvalidIndex:
      return "invalid-index";
  }
  return "unknown";
}

const char* precisionName(Precision p) {
  switch (p) {
    case Precision::kFast:
      return "fast";
    case Precision::kRefined:
      return "refined";
    case Precision::kExact:
      return "exact";
    case Precision::kDeterministic:
      return "deterministic";
  }
  return "unknown";
}

bool parsePrecision(const char* name, Precision* out) {
  if (name == nullptr || out == nullptr) return false;
  for (Precision p :
       {Precision::kFast, Precision::kRefined, Precision::kExact, Precision::kDeterministic}) {
    const char* candidate = precisionName(p);
    size_t i = 0;
    while (name[i] != '\0' && candidate[i] != '\0' &&
           std::tolower(static_cast<unsigned char>(name[i])) == candidate[i]) {
      ++i;
    }
    if (name[i] == '\0' && candidate[i] == '\0') {
      *out = p;
      return true;
    }
  }
  return false;
}

}  // namespace vertexpipe
