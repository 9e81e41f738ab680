#!/usr/bin/env python3
"""The moment-arm tables of docs/muscles.md from holzbaur_moment_arms.json
(written by `holzbaur_map.py OSIM --compare holzbaur_moment_arms.json`) and
holzbaur_wrist_moment_arms.json (`holzbaur_map.py OSIM --variant wrist
--compare holzbaur_wrist_moment_arms.json`).

    python3 moment_arm_table.py holzbaur_moment_arms.json
"""
import json
import sys

# The driver's range of motion in the thesis sweep (SWA -60..60 deg, the three
# shoulder settings), for the second figure of each cell.
# The wrist variant's sweep (`driver-arm sweep --model wrist`, SWA -90..90 deg,
# the default springs) reaches 11 deg of wrist flexion and 6 deg of deviation:
# the second figure is over -10..10 deg.
RANGES = {"beta1": (20, 60), "beta2": (70, 100), "gamma2": (-10, 20), "wrist_flex": (-10, 10), "wrist_dev": (-10, 10)}
TITLES = {
    "beta1": "shoulder flexion 0–90°",
    "beta2": "elbow flexion 40–130°",
    "gamma2": "humeral rotation −40…20°",
    "wrist_flex": "wrist flexion −60…60°",
    "wrist_dev": "wrist deviation −10…25°",
}

muscles = json.load(open(sys.argv[1]))
print("| muscle (Holzbaur) | " + " | ".join(TITLES[s["driver"]] for s in muscles[0]["sweeps"]) + " |")
print("|---" * (1 + len(muscles[0]["sweeps"])) + "|")
for m in muscles:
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
