#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes the .gltf seeds of fuzz_mesh_gltf from the .glb ones: the JSON chunk with the binary
chunk embedded as a base64 data URI (a .gltf loaded from memory cannot reference a file).
Usage: glb_to_gltf.py corpus/fuzz_mesh_glb/tube2.glb corpus/fuzz_mesh_gltf/tube2.gltf"""
import base64
import json
import struct
import sys


def main(src, dst):
    data = open(src, "rb").read()
    magic, _, _ = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF", "not a binary glTF file"
    offset, doc, binary = 12, None, b""
    while offset < len(data):
        length, kind = struct.unpack_from("<I4s", data, offset)
        chunk = data[offset + 8: offset + 8 + length]
        if kind == b"JSON":
            doc = json.loads(chunk)
        elif kind == b"BIN\x00":
            binary = chunk
        offset += 8 + length
    doc["buffers"][0]["uri"] = ("data:application/octet-stream;base64," +
                                base64.b64encode(binary).decode())
    with open(dst, "w") as f:
        json.dump(doc, f, separators=(",", ":"))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
