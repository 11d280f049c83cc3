#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Instruction counts per vertex of a stage's steady-state loops, from a built kernel object.

    kernel_counts.py OBJECT 'TransformStage<...Lane, 4, (...NormalSource)1, true>::run' WIDTH [--mca CPU]

OBJECT is one of the build's kernel objects (e.g. build/src/kernels/CMakeFiles/
vertexpipe_isa_avx2_k4.dir/kernel_avx2.cpp.o), the second argument a substring of the
demangled function name, WIDTH the ISA's lanes (one loop iteration handles WIDTH vertices).
Each innermost loop of the function of 32 instructions or more is a steady state (a stage has
one per compile-time branch of its loop, e.g. with and without P_c): its instructions are
classed as loads, stores, multiply-adds, other FP arithmetic, shuffles and integer operations,
and divided by WIDTH. Loads are also counted in load slots: a vector load takes
--vector-load-slots of the --load-slots a cycle (2 of 4 on Zen 5, measured by
vertexpipe-port-limits: 2 vector loads or 4 integer loads a cycle, docs/benchmark.md), so
slots / load-slots is a lower bound on the loop's cycles. With --mca CPU the loop body also goes
through llvm-mca for that CPU model (e.g. znver3, skylake-avx512), which prints the modelled
cycles per iteration and the port pressure. Counts only: the cycles it models are not
measurements.
"""
import argparse
import re
import subprocess
import sys
from collections import Counter

SHUFFLES = re.compile(r"^v?(perm|shuf|unpck|insert|extract|broadcast|pshuf|punpck|pmovzx|movlhps|movhlps|blend|align|vpermi2|vpermt2|pextr|pinsr|movsh|movsl|movddup)")
FMA = re.compile(r"^v?f(n)?m(add|sub)")
FP = re.compile(r"^v?(mul|add|sub|div|sqrt|rsqrt|min|max|and|andn|or|xor|cmp)(p|s)s")
VEC_INT = re.compile(r"^vp(min|max|add|sub|and|or|xor|sll|srl|sra|mull|cmp)")


def disassemble(obj):
    out = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", obj], check=True,
                         capture_output=True, text=True).stdout
    functions, name = {}, None
    for line in out.splitlines():
        header = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if header:
            name = header.group(1)
            functions[name] = []
            continue
        insn = re.match(r"^\s+([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if insn and name:
            functions[name].append((int(insn.group(1), 16), insn.group(2), insn.group(3)))
    return functions


def innermost_loops(insns, smallest=32):
    """[(first, last)] index ranges of the loops (backward branches) with no loop inside."""
    addresses = {a: i for i, (a, _, _) in enumerate(insns)}
    loops = []
    for i, (address, mnemonic, operands) in enumerate(insns):
        target = re.match(r"([0-9a-f]+)", operands) if mnemonic.startswith("j") else None
        if target and int(target.group(1), 16) < address and int(target.group(1), 16) in addresses:
            loops.append((addresses[int(target.group(1), 16)], i))
    loops = [l for l in loops if l[1] - l[0] + 1 >= smallest]
    inner = [l for l in loops
             if not any(o != l and l[0] <= o[0] and o[1] <= l[1] for o in loops)]
    if not inner:
        sys.exit("no loop found")
    # A loop rotated by the compiler has two backward branches over almost the same body: keep
    # the first of overlapping ranges.
    kept = []
    for loop in sorted(set(inner)):
        if not kept or loop[0] > kept[-1][1]:
            kept.append(loop)
    return kept


def classify(mnemonic, operands):
    memory = "(" in operands
    dest_is_memory = memory and operands.rstrip().endswith(")")
    kinds = []
    if memory and not mnemonic.startswith("lea") and not mnemonic.startswith("nop"):
        if dest_is_memory and "," in operands:
            kinds.append("store")
        else:
            kinds.append("load")
            kinds.append("vector load" if "mm" in operands else "integer load")
    if FMA.match(mnemonic):
        kinds.append("multiply-add")
    elif FP.match(mnemonic):
        kinds.append("fp arithmetic")
    elif SHUFFLES.match(mnemonic):
        kinds.append("shuffle")
    elif VEC_INT.match(mnemonic):
        kinds.append("vector integer")
    elif not mnemonic.startswith("v") and not mnemonic.startswith("j") and not memory:
        kinds.append("integer")
    elif mnemonic.startswith("j"):
        kinds.append("branch")
    return kinds


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("object")
    parser.add_argument("function")
    parser.add_argument("width", type=int)
    parser.add_argument("--mca", metavar="CPU")
    parser.add_argument("--load-slots", type=int, default=4, help="load slots a cycle")
    parser.add_argument("--vector-load-slots", type=int, default=2,
                        help="slots one vector load takes")
    args = parser.parse_args()
    functions = disassemble(args.object)
    matches = [n for n in functions if args.function in n]
    if len(matches) != 1:
        sys.exit(f"{len(matches)} functions match; be more specific:\n" + "\n".join(matches))
    print(matches[0])
    insns = functions[matches[0]]
    for first, last in innermost_loops(insns):
        loop = insns[first:last + 1]
        counts = Counter()
        for _, mnemonic, operands in loop:
            counts["instructions"] += 1
            for kind in classify(mnemonic, operands):
                counts[kind] += 1
        slots = args.vector_load_slots * counts["vector load"] + counts["integer load"]
        print(f"loop at {loop[0][0]:#x}: {len(loop)} instructions for {args.width} vertices")
        for kind in ["instructions", "load", "vector load", "integer load", "store",
                     "multiply-add", "fp arithmetic", "shuffle", "vector integer", "integer",
                     "branch"]:
            print(f"  {kind:15s} {counts[kind] / args.width:7.2f} per vertex")
        print(f"  {'load slots':15s} {slots / args.width:7.2f} per vertex: at least "
              f"{slots / args.load_slots / args.width:.2f} cycles per vertex")
        if args.mca:
            # Branches and their symbolic targets mean nothing to llvm-mca's steady state.
            body = "\n".join(f"{m} {o}".split("#")[0] for _, m, o in loop if not m.startswith("j"))
            result = subprocess.run(["llvm-mca", f"-mcpu={args.mca}", "-iterations=200",
                                     "--output-asm-variant=0"], input=".att_syntax\n" + body,
                                    capture_output=True, text=True)
            print(result.stdout[:3000] if result.returncode == 0 else result.stderr[:2000])


if __name__ == "__main__":
    main()
