#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Instruction counts per vertex of a stage's steady-state loop, from a built kernel object.

    kernel_counts.py OBJECT 'TransformStage<...Lane, 4, (...NormalSource)1, true>::run' WIDTH [--mca CPU]

OBJECT is one of the build's kernel objects (e.g. build/src/kernels/CMakeFiles/
vertexpipe_isa_avx2_k4.dir/kernel_avx2.cpp.o), the second argument a substring of the
demangled function name, WIDTH the ISA's lanes (one loop iteration handles WIDTH vertices).
The largest loop of the function (the longest backward branch) is taken as the steady state:
its instructions are classed as loads, stores, multiply-adds, other FP arithmetic, shuffles
and integer operations, and divided by WIDTH. With --mca CPU the loop body also goes through
llvm-mca for that CPU model (e.g. znver3, skylake-avx512), which prints the modelled cycles
per iteration and the port pressure. Counts only: the cycles it models are not measurements.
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


def largest_loop(insns):
    best = None
    addresses = [a for a, _, _ in insns]
    for i, (address, mnemonic, operands) in enumerate(insns):
        if not mnemonic.startswith("j"):
            continue
        target = re.match(r"([0-9a-f]+)", operands)
        if not target:
            continue
        target = int(target.group(1), 16)
        if target < address and target in addresses:
            start = addresses.index(target)
            if best is None or i - start > best[1] - best[0]:
                best = (start, i)
    if best is None:
        sys.exit("no loop found")
    return insns[best[0]:best[1] + 1]


def classify(mnemonic, operands):
    memory = "(" in operands
    dest_is_memory = memory and operands.rstrip().endswith(")")
    kinds = []
    if memory and not mnemonic.startswith("lea") and not mnemonic.startswith("nop"):
        kinds.append("store" if dest_is_memory and "," in operands else "load")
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
    args = parser.parse_args()
    functions = disassemble(args.object)
    matches = [n for n in functions if args.function in n]
    if len(matches) != 1:
        sys.exit(f"{len(matches)} functions match; be more specific:\n" + "\n".join(matches))
    loop = largest_loop(functions[matches[0]])
    counts = Counter()
    for _, mnemonic, operands in loop:
        counts["instructions"] += 1
        for kind in classify(mnemonic, operands):
            counts[kind] += 1
    print(matches[0])
    print(f"loop: {len(loop)} instructions for {args.width} vertices")
    for kind in ["instructions", "load", "store", "multiply-add", "fp arithmetic", "shuffle",
                 "vector integer", "integer", "branch"]:
        print(f"  {kind:15s} {counts[kind] / args.width:7.2f} per vertex")
    if args.mca:
        # Branches and their symbolic targets mean nothing to llvm-mca's steady state.
        body = "\n".join(f"{m} {o}".split("#")[0] for _, m, o in loop if not m.startswith("j"))
        result = subprocess.run(["llvm-mca", f"-mcpu={args.mca}", "-iterations=200",
                                 "--output-asm-variant=0"], input=".att_syntax\n" + body,
                                capture_output=True, text=True)
        print(result.stdout[:3000] if result.returncode == 0 else result.stderr[:2000])


if __name__ == "__main__":
    main()
