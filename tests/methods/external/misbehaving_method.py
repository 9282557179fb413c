#!/usr/bin/env python3
"""A deliberately faulty external method for the failure tests. It answers h_M = h (every
problem ok, no internal wrench) except at problem 2, where MODE (argv[1]) picks the fault."""
import json
import sys
import time

mode = sys.argv[1]


def answer(problem, **fields):
    out = {"id": problem["id"], "status": "ok",
           "manipulation": [e["force"] + e.get("torque", [0, 0, 0]) for e in problem["effectors"]]}
    out.update(fields)
    print(json.dumps(out), flush=True)


for k, line in enumerate(sys.stdin):
    problem = json.loads(line)
    n = len(problem["effectors"])
    if k == 2:
        if mode == "crash":
            raise RuntimeError("deliberate crash")
        if mode == "hang":
            time.sleep(600)
        if mode == "exit":  # closes stdout before answering
            sys.exit(0)
        if mode == "garbage":
            print("this is not json", flush=True)
            continue
        if mode == "twice":
            answer(problem)
            answer(problem)
            continue
        if mode == "silent":  # answers nothing and waits for more input
            continue
        if mode == "nan":  # Python's json writes NaN, which is not JSON
            answer(problem, manipulation=[[float("nan")] * 6] * n)
            continue
        if mode == "null":
            answer(problem, manipulation=[[None] * 6] * n)
            continue
        if mode == "dims":
            answer(problem, manipulation=[[0.0] * 6] * (n - 1))
            continue
        if mode == "short":
            answer(problem, manipulation=[[0.0] * 5] * n)
            continue
        if mode == "status":
            answer(problem, status="fine")
            continue
        if mode == "failed":
            print(json.dumps({"id": problem["id"], "status": "failed", "message": "diverged"}),
                  flush=True)
            continue
    if mode == "slow":
        time.sleep(0.05)
    if mode == "stderr":  # more than a pipe holds, on every problem
        sys.stderr.write("x" * 200000 + "\n")
        sys.stderr.flush()
    answer(problem)

if mode == "extra":
    print(json.dumps({"id": 999, "status": "ok"}), flush=True)
if mode == "exit_code":
    sys.exit(3)
