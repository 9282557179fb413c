#!/usr/bin/env python3
"""The pseudoinverse decomposition h_M = G+ G h [Donner2018 eq. 7] as a WrenchBench external
method: one problem line in on stdin, one result line out on stdout (bench decompose's JSON
Lines). Run it with: bench decompose --method external --param 'command=python3 THIS_FILE'."""
import json
import sys

import numpy as np

for line in sys.stdin:
    problem = json.loads(line)
    effectors = problem["effectors"]
    h = np.concatenate([e["force"] + e.get("torque", [0, 0, 0]) for e in effectors])
    G = np.hstack([np.block([[np.eye(3), np.zeros((3, 3))],  # G of [Donner2018 eq. 1]
                             [np.cross(np.eye(3), e["position"]), np.eye(3)]])
                   for e in effectors])
    h_M = np.linalg.pinv(G) @ G @ h
    answer = {"id": problem["id"], "status": "ok", "manipulation": h_M.reshape(-1, 6).tolist()}
    print(json.dumps(answer), flush=True)
