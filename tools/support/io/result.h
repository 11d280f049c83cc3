// SPDX-License-Identifier: MIT
// The outcome of an I/O call (loading a mesh, parsing a scene, writing outputs). Unlike the core
// library's vertexpipe::Status, the message is built at run time: it names the file and the
// problem ("tube.glb: glTF buffer 0 is missing", "scene.json: /camera/eye/1: expected a number").
// The I/O layer runs at load time, so it may allocate.
#pragma once

#include <string>
#include <utility>

namespace vertexpipe::io {

struct Result {
  std::string error;  // empty on success

  bool ok() const { return error.empty(); }
  explicit operator bool() const { return ok(); }

  static Result success() { return {}; }
  static Result failure(std::string message) { return Result{std::move(message)}; }
};

}  // namespace vertexpipe::io
