#!/usr/bin/env python3
"""The moment-arm table of docs/muscles.md from holzbaur_moment_arms.json
(written by `holzbaur_map.py OSIM --compare holzbaur_moment_arms.json`).

    python3 moment_arm_table.py holzbaur_moment_arms.json
"""
import json
import sys

# The driver's range of motion in the thesis sweep (SWA -60..60 deg, the three
# shoulder settings), for the second figure of each cell.
RANGES = {"beta1": (20, 60), "beta2": (70, 100), "gamma2": (-10, 20)}

print("| muscle (Holzbaur) | shoulder flexion 0–90° | elbow flexion 40–130° | humeral rotation −40…20° |")
print("|---|---|---|---|")
for m in json.load(open(sys.argv[1])):
    cells = []
    for s in m["sweeps"]:
        v = s["values"]
        lo, hi = RANGES[s["driver"]]
        big = max(abs(x["holzbaur_m"]) for x in v) * 1000
        if big < 0.5 and max(abs(x["driver_m"]) for x in v) * 1000 < 0.5:
            cells.append("—")
            continue
        err = max(abs(x["driver_m"] - x["holzbaur_m"]) for x in v) * 1000
        err_in = max(abs(x["driver_m"] - x["holzbaur_m"]) for x in v if lo <= x["angle_deg"] <= hi) * 1000
        cells.append(f"{big:.1f} / {err:.1f} ({err_in:.1f})")
    print(f"| {m['name']} ({m['holzbaur']}) | " + " | ".join(cells) + " |")
