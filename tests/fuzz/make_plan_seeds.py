#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes the seed corpus of fuzz_plan (tests/fuzz/corpus/fuzz_plan).

The byte layout is the order in which fuzz_plan.cpp reads its input: keep the two in step.
Each seed is one scene and one way of calling the plan; libFuzzer mutates from there. Seeds are
valid cases (so the fuzzer starts past validation, deep in bind and run) and a few near-valid
ones, each one field away from valid.
"""
import os
import struct
import sys

OUT = {"position": 1, "clip": 2, "normal": 4, "texcoord": 8, "tangent": 16, "bitangent": 32}
SIGN = {"flip": 0, "copy": 1}
TEXGEN = {"none": 0, "pass": 1, "normal": 2, "position": 3, "reflection": 4, "sphere": 5}
PRECISION = {"fast": 0, "refined": 1, "exact": 2, "deterministic": 3}
ISA = {"auto": 0, "scalar": 1, "sse41": 2, "avx2": 3, "avx512": 4}
RUN = {"whole": 0, "range": 1, "bad_range": 2, "convenience": 3, "split": 4, "other_plan": 5,
       "scalar_agreement": 6}
# One placement byte per stream slot, in placeStreams' order: InputStreams' position, normal,
# texcoord, u8, u16 and weight (8 influences each), OutputStreams' position, clip, normal and
# texcoord, then the tangent streams (placed last): in 4, out 4 tangent, 3 bitangent.
STREAMS = (3 + 3 + 2 + 8 + 8 + 8) + (3 + 4 + 3 + 4) + (4 + 4 + 3)


def nice_matrix(scale, tx, ty, tz):
    # takeMatrix kind 1: scale and translation from bytes, value = (b - 128) / 64.
    enc = lambda v: max(0, min(255, int(round(v * 64 + 128))))
    return bytes([1, enc(scale), enc(scale), enc(scale), enc(tx), enc(ty), enc(tz)])


IDENTITY = bytes([0])


def seed(influences=0, weights="explicit", index="u8", bones=0, bone_matrix=False,
         normalize=True, texgen="none", orthogonal=False, right=False, count=2, projected=False,
         divide=False, outputs=("position",), precision="refined", bounds=False, morph_targets=0,
         morph_flags=0, morph_weights=b"", morph_streams=b"", orthogonalize=False,
         normalize_tangent=True, sign="flip", isa="auto", frame_mode=0,
         vertices=64, streams=None, run="whole", run_high=0, raw_fill=False, tail=b"",
         scene_bytes=None):
    b = bytearray()
    if scene_bytes is not None:
        b += scene_bytes
    else:
        b.append(influences)
        b.append(1 if weights == "implicit" else 0)
        b.append(1 if index == "u16" else 0)
        if influences == 0:
            b.append(0)
        elif bones <= 64:
            b.append(bones - 1)
        else:
            b.append(200)
            b += struct.pack("<H", bones - 1)
        b.append(1 if bone_matrix else 0)
        b.append(1 if normalize else 0)
        b.append(TEXGEN[texgen])
        b.append(1 if orthogonal else 0)
        b.append(1 if right else 0)
        b.append(count - 2)
        b.append(1 if projected else 0)
        b.append(1 if divide else 0)
        b.append(sum(OUT[o] for o in outputs) - 1)
        b.append(PRECISION[precision])
        b.append(1 if bounds else 0)
        b.append(morph_targets)
        if morph_targets:
            b.append(morph_flags)
        b.append(1 if orthogonalize else 0)
        b.append(1 if normalize_tangent else 0)
        b.append(SIGN[sign])
        bones_in_frame = bones
    b.append(ISA[isa])
    b.append(frame_mode)
    for i in range(bones if scene_bytes is None else 0):
        b += nice_matrix(1.0, (i % 7) / 8.0, (i % 5) / 8.0, 0.0)
    b += IDENTITY  # world
    b += nice_matrix(1.0, 0.0, 0.0, 1.5)  # view: the mesh in front of the camera
    b += IDENTITY  # projection
    b += nice_matrix(0.25, 0.5, 0.5, 0.0)  # texture
    b += morph_weights  # one byte per morph target: (b - 100) / 50
    if isinstance(vertices, bytes):
        b += vertices
    else:
        b.append(0)
        b += struct.pack("<H", vertices)
    given = list(streams) if streams is not None else []
    b += bytes(given + [0] * (STREAMS - len(given)))
    b.append(0)  # out.memory: cached
    b += morph_streams  # per target its streams, then the target count byte
    b.append(RUN[run] + 7 * run_high)
    b.append(1 if raw_fill else 0)
    b += tail if tail else bytes(range(0, 256, 3))
    return bytes(b)


SEEDS = {
    "empty": b"",
    "static_position": seed(vertices=5),
    "torus_sphere_map": seed(texgen="sphere", outputs=("position", "normal", "texcoord"),
                             vertices=100),
    "skin4_u8_reflect_all_deterministic": seed(
        influences=4, bones=64, texgen="reflection", precision="deterministic",
        outputs=("position", "clip", "normal", "texcoord"), vertices=77, run="scalar_agreement"),
    # The run-time influence count (5..8): every output against the scalar lane, and u16 with
    # the implied eighth weight split across ranges.
    "skin8_u8_reflect_all_deterministic": seed(
        influences=8, bones=40, texgen="reflection", precision="deterministic",
        outputs=("position", "clip", "normal", "texcoord"), vertices=77, run="scalar_agreement"),
    "skin6_u16_implicit_split": seed(
        influences=6, weights="implicit", index="u16", bones=300, outputs=("position", "normal"),
        vertices=53, run="split", run_high=3),
    "skin2_u16_implicit_projected_split": seed(
        influences=2, weights="implicit", index="u16", bones=300, texgen="position", count=4,
        projected=True, divide=True, precision="exact", isa="avx2",
        outputs=("position", "texcoord"), vertices=49, run="split", run_high=4,
        tail=struct.pack("<H", 17) + bytes(range(1, 200, 7))),
    "skin3_pass_through_scalar_fast": seed(
        influences=3, bones=12, texgen="pass", count=3, precision="fast", isa="scalar",
        outputs=("clip", "texcoord"), vertices=33, run="convenience"),
    "skin1_orthogonal_right_range": seed(
        influences=1, bones=1, bone_matrix=True, texgen="sphere", orthogonal=True, right=True,
        outputs=("normal", "texcoord"), vertices=300, run="range",
        tail=struct.pack("<II", 5, 250) + bytes(range(3, 250, 5))),
    "bad_range_overflow": seed(vertices=20, run="bad_range",
                               tail=struct.pack("<QQ", 2**64 - 1, 2)),
    "other_plans_binding": seed(influences=2, bones=8, outputs=("position",), vertices=10,
                                run="other_plan"),
    "vertex_count_overflow": seed(vertices=bytes([250])),
    # Near-valid: one field or stream away from a valid case.
    # Stream modes 5 and 6 read their parameters right after the mode byte.
    "alias_output_onto_input": seed(
        vertices=40, streams=[0] * 32 + [6] + list(struct.pack("<HH", 0, 200)) + [0] * 13),
    "null_normal_with_size": seed(texgen="normal", outputs=("normal", "texcoord"), vertices=16,
                                  streams=[0, 0, 0, 7] + [0] * 42),
    "short_weight_stream": seed(influences=2, bones=4, vertices=16,
                                streams=[0] * 24 + [5, 0] + [0] * 21),
    "palette_size_mismatch": seed(influences=2, bones=4, frame_mode=15, vertices=8),
    "second_setframe_short": seed(influences=4, bones=6, frame_mode=240, vertices=24),
    "no_setframe": seed(influences=1, bones=2, frame_mode=224, vertices=24),
    "influences_out_of_range": seed(influences=250, bones=4, vertices=8),
    "unknown_isa": seed(vertices=8)[:19] + bytes([250]) + seed(vertices=8)[20:],  # 19 scene bytes
    "bounds_clip_only_split": seed(influences=2, bones=5, bounds=True, outputs=("clip",),
                                   vertices=70, run="split", run_high=3),
    "bounds_sphere_range": seed(bounds=True, texgen="sphere", outputs=("position", "texcoord"),
                                 vertices=45, run="range",
                                 tail=struct.pack("<II", 3, 40) + bytes(range(5, 250, 3))),
    "unknown_bounds": seed(vertices=8)[:14] + bytes([250]) + seed(vertices=8)[15:],
    # Morph targets (flags: 1 sparse, 2 no positions, 4 normals, 8 renormalize, 16 tangents). Per
    # target one mode byte (sparse, even: a valid list of every (1 + mode / 2 % 4)-th vertex;
    # otherwise the index is placed like any stream, one more byte), then nine delta placements
    # (position, normal, tangent).
    "morph_dense_pn_split": seed(
        influences=2, bones=4, outputs=("position", "normal"), morph_targets=3, morph_flags=4,
        morph_weights=bytes([125, 100, 60]), morph_streams=bytes([0] * 33 + [0]), vertices=70,
        run="split", run_high=2),
    "morph_sparse_renormalize_deterministic": seed(
        influences=4, bones=8, texgen="reflection", outputs=("position", "normal", "texcoord"),
        precision="deterministic", morph_targets=2, morph_flags=1 | 4 | 8,
        morph_weights=bytes([150, 75]), morph_streams=bytes([2] + [0] * 9 + [4] + [0] * 9 + [0]),
        vertices=53, run="scalar_agreement"),
    "morph_sparse_range": seed(
        outputs=("position",), morph_targets=4, morph_flags=1, morph_weights=bytes([110, 90, 100, 140]),
        morph_streams=bytes(([0] + [0] * 9) * 4 + [0]), vertices=90, run="range",
        tail=struct.pack("<II", 17, 60) + bytes(range(5, 250, 3))),
    "morph_unsorted_indices": seed(
        outputs=("position",), morph_targets=1, morph_flags=1, morph_weights=bytes([120]),
        morph_streams=bytes([1] + [0] * 10 + [0]), vertices=30),
    "morph_nan_weight": seed(
        outputs=("position",), morph_targets=1, morph_weights=bytes([255]) + struct.pack("<f", float("nan")),
        morph_streams=bytes([0] * 11 + [0]), vertices=30),
    "morph_dense_pnt_tangent_frame_split": seed(
        influences=2, bones=4, outputs=("position", "normal", "tangent", "bitangent"),
        morph_targets=2, morph_flags=4 | 16, morph_weights=bytes([125, 60]),
        morph_streams=bytes([0] * 22 + [0]), vertices=70, run="split", run_high=2),
    "morph_sparse_tangent_renormalize_deterministic": seed(
        influences=1, bones=3, normalize_tangent=False, precision="deterministic",
        outputs=("position", "tangent"), morph_targets=2, morph_flags=1 | 8 | 16,
        morph_weights=bytes([150, 75]), morph_streams=bytes([2] + [0] * 9 + [6] + [0] * 9 + [0]),
        vertices=53, run="scalar_agreement"),
    "tangent_frame_skin2_split": seed(
        influences=2, bones=6, orthogonalize=True,
        outputs=("position", "normal", "tangent", "bitangent"), vertices=70, run="split",
        run_high=2),
    "bitangent_only_copy_w_deterministic": seed(
        influences=4, bones=10, sign="copy", precision="deterministic", outputs=("bitangent",),
        vertices=150, run="scalar_agreement"),
    "tangent_unnormalized_interleaved": seed(
        normalize_tangent=False, outputs=("position", "tangent"), vertices=41,
        streams=[3] * 3 + [0] * 43 + [3] * 4),
    "orthogonalize_without_tangent_output": seed(orthogonalize=True, vertices=8),
    "raw_matrices_raw_fill": seed(influences=2, bones=3, texgen="sphere",
                                  outputs=("normal", "texcoord"), vertices=64, raw_fill=True,
                                  tail=struct.pack("<8f", float("nan"), float("inf"), 1e-40,
                                                   -0.0, 1e30, -1e-30, 3.0, 0.5)),
}


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__),
                                                             "corpus", "fuzz_plan")
    os.makedirs(out, exist_ok=True)
    for name, data in SEEDS.items():
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)
    print(f"wrote {len(SEEDS)} seeds to {out}")


if __name__ == "__main__":
    main()
