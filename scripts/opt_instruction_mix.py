#!/usr/bin/env python3
"""Executed instructions and floating-point operations of opt's ipm, per interior-point iteration.

Runs one opt_benchmark case under valgrind's callgrind (instruction-level counts), disassembles
the benchmark binary with objdump and weighs each executed instruction of the binary's own code
by its floating-point operations: a fused multiply-add counts 2 per lane, an add, subtract,
multiply, divide, square root, minimum or maximum 1 per lane (4 lanes in a ymm register, 2 in an
xmm register's packed form, 1 in a scalar form). The totals are divided by the number of
interior-point iterations, counted as the calls of the solver's Nesterov–Todd scaling (one per
iteration). Machines without hardware performance counters (virtual machines) can measure the
instruction mix this way; comparing it with the benchmark's time per iteration gives
instructions per cycle and the fraction of the core's floating-point peak.

Valgrind does not execute AVX-512, so the solver's packed kernels run their x86-64-v3 (AVX2,
FMA) version here: the same arithmetic as the x86-64-v4 version a native run selects, in more
instructions (16 vector registers instead of 32, so more spills).

usage: scripts/opt_instruction_mix.py [--bench PATH] [--filter REGEX] [--min-time S]
"""
import argparse
import collections
import os
import re
import shutil
import subprocess
import sys
import tempfile

# Floating-point operations per lane of an instruction, by mnemonic.
FMA = re.compile(r"^vf(n)?m(add|sub|addsub|subadd)\d+[ps]d$")
ARITH = re.compile(r"^v?(add|sub|mul|div|sqrt|min|max)[ps]d$")
SCALING = "wb::socp::Solver::ComputeScaling()"


def lanes(mnemonic, operands):
    if mnemonic.endswith("sd"):
        return 1
    if "zmm" in operands:
        return 8
    if "ymm" in operands:
        return 4
    return 2


def parse_callgrind(path, binary_name):
    """Self cost (Ir) per instruction address of the binary's code, and its calls of SCALING."""
    names = {}  # compressed name ids: (kind, id) -> name
    cost = collections.Counter()
    obj = None
    addr = 0
    skip_next = False  # the line after calls= carries the call's inclusive cost
    scaling_calls = 0
    callee = ""
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            m = re.match(r"^(c?)(ob|fn|fl|fi|fe)=\((\d+)\)(?: (.*))?$", line)
            if m:
                key = ("fl" if m.group(2) in ("fi", "fe") else m.group(2), m.group(3))
                if m.group(4):
                    names[key] = m.group(4)
                name = names.get(key, "")
                if m.group(2) == "ob" and not m.group(1):
                    obj = name
                if m.group(1) == "c" and m.group(2) == "fn":
                    callee = name
                continue
            if line.startswith("calls="):
                calls = int(line.split("=")[1].split()[0])
                # Calls from the binary's own code only: the dynamic linker also calls the
                # multiversioned function's resolver, under the same name, once at load time.
                if (callee.startswith(SCALING) and obj
                        and os.path.basename(obj) == binary_name):
                    scaling_calls += calls
                skip_next = True
                continue
            if not line or line[0] not in "+-*0123456789":
                continue
            parts = line.split()
            a = parts[0]
            if a.startswith("0x"):
                addr = int(a, 16)
            elif a[0] in "+-":
                step = int(a[1:], 16) if a[1:].startswith("0x") else int(a[1:])
                addr += step if a[0] == "+" else -step
            if skip_next:
                skip_next = False
                continue
            if obj and os.path.basename(obj) == binary_name and len(parts) >= 3:
                cost[addr] += int(parts[2])
    return cost, scaling_calls


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bench", default="build/release/tests/benchmarks/opt_benchmark")
    parser.add_argument("--filter", default="BM_OptIpmCold/2$")
    parser.add_argument("--min-time", default="1")
    args = parser.parse_args()
    for tool in ("valgrind", "objdump"):
        if not shutil.which(tool):
            sys.exit(f"opt_instruction_mix: {tool} is not installed (apt-get install "
                     f"{'valgrind' if tool == 'valgrind' else 'binutils'})")
    if not os.access(args.bench, os.X_OK):
        sys.exit(f"opt_instruction_mix: no benchmark binary at {args.bench} (build Release first)")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "callgrind.out")
        run = subprocess.run(["valgrind", "--tool=callgrind", "--dump-instr=yes",
                              f"--callgrind-out-file={out}", args.bench,
                              f"--benchmark_filter={args.filter}",
                              f"--benchmark_min_time={args.min_time}"],
                             capture_output=True, text=True)
        if run.returncode != 0 or not os.path.exists(out):
            sys.exit(f"opt_instruction_mix: the benchmark failed under valgrind:\n{run.stderr}")
        cost, iterations = parse_callgrind(out, os.path.basename(args.bench))
    if iterations == 0:
        sys.exit(f"opt_instruction_mix: '{args.filter}' ran no interior-point iteration")
    disassembly = subprocess.run(["objdump", "-d", "--no-show-raw-insn", args.bench],
                                 capture_output=True, text=True, check=True).stdout
    instructions = 0
    flops = collections.Counter()
    for line in disassembly.splitlines():
        m = re.match(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if not m:
            continue
        count = cost.get(int(m.group(1), 16), 0)
        if not count:
            continue
        instructions += count
        mnemonic, operands = m.group(2), m.group(3)
        if FMA.match(mnemonic):
            flops["fused multiply-add"] += 2 * lanes(mnemonic, operands) * count
        elif ARITH.match(mnemonic):
            kind = ARITH.match(mnemonic).group(1)
            flops[kind] += lanes(mnemonic, operands) * count
    total = sum(flops.values())
    print(f"{args.filter}: {iterations} interior-point iterations (the whole run, every "
          f"benchmark round)")
    print(f"  per iteration: {instructions / iterations:,.0f} instructions, "
          f"{total / iterations:,.0f} floating-point operations "
          f"({total / instructions:.2f} per instruction)")
    for kind, value in flops.most_common():
        print(f"    {kind:>18}: {value / iterations:10,.0f}")
    print("  (setup and the benchmark's own code are included; the x86-64-v3 kernels run)")


if __name__ == "__main__":
    main()
