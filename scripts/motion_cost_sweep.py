#!/usr/bin/env python3
"""Error against motion for runs trained at different motion costs (--motion-cost), over seeds:
per cost and method, the mean (and standard deviation over the seeds) of the test error x1000,
the azimuth and elevation steps an episode's motions travel, and what that travel costs at the
run's own price and at the dearest price among the folders (so the free run's route is priced
too). Reads each run folder's run.json, results.json and behaviour.json; a folder of
`--seeds` runs (seed_<s>/ inside) counts each seed once.

usage: python3 scripts/motion_cost_sweep.py FOLDER [FOLDER ...] [--methods a,b]
"""
import json
import math
import pathlib
import sys


def runs(folder):
    folder = pathlib.Path(folder)
    seeds = sorted(folder.glob("seed_*/results.json"))
    return [p.parent for p in seeds] if seeds else [folder]


def one_run(run, methods):
    settings = json.loads((run / "run.json").read_text())["settings"]
    price = (settings["train.loss.motion_cost.azimuth"], settings["train.loss.motion_cost.elevation"])
    results = json.loads((run / "results.json").read_text())["methods"]
    behaviour = json.loads((run / "behaviour.json").read_text())["methods"]
    out = {}
    for m in methods:
        b = behaviour[m]["all"]
        per_episode = b["motions"] / b["episodes"]
        az = b["mean_abs_d_azimuth"] * per_episode
        el = b["mean_abs_d_elevation"] * per_episode
        out[m] = {"error": results[m]["average"], "azimuth": az, "elevation": el,
                  "cost": 1e3 * (price[0] * az + price[1] * el)}
    return price, settings["train.seed"], out


def mean_sd(values):
    m = sum(values) / len(values)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else 0
    return m, sd


def main(argv):
    methods = ["rnd-actions", "lookaround"]
    folders = []
    for a in argv:
        if a.startswith("--methods="):
            methods = a.split("=", 1)[1].split(",")
        else:
            folders.append(a)
    if not folders:
        sys.exit(__doc__)
    table = [(f, [one_run(r, methods) for r in runs(f)]) for f in folders]
    dear = max((rows[0][0] for _, rows in table), key=lambda p: p[0] + p[1])
    print("| motion cost (x1e-3 per step: azimuth, elevation) | method | seeds | error x1000 "
          "| azimuth steps / episode | elevation steps / episode | motion cost x1000 / episode "
          f"| at {dear[0] * 1e3:g}, {dear[1] * 1e3:g} |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for folder, rows in table:
        for r in rows:
            for v in r[2].values():
                v["dear"] = 1e3 * (dear[0] * v["azimuth"] + dear[1] * v["elevation"])
        price = rows[0][0]
        if any(r[0] != price for r in rows):
            sys.exit(f"{folder}: its seeds were trained at different motion costs")
        label = "none" if price == (0, 0) else f"{price[0] * 1e3:g}, {price[1] * 1e3:g}"
        for m in methods:
            cells = []
            for key in ("error", "azimuth", "elevation", "cost", "dear"):
                mu, sd = mean_sd([r[2][m][key] for r in rows])
                cells.append(f"{mu:.2f} ± {sd:.2f}")
            seeds = "/".join(str(r[1]) for r in rows)
            print(f"| {label} | {m} | {seeds} | " + " | ".join(cells) + " |")
    print()
    print("Per seed (azimuth steps / episode of lookaround):")
    for folder, rows in table:
        if "lookaround" in methods:
            per = ", ".join(f"seed {r[1]}: {r[2]['lookaround']['azimuth']:.2f} "
                            f"(error {r[2]['lookaround']['error']:.2f})" for r in rows)
            print(f"- {folder}: {per}")


if __name__ == "__main__":
    main(sys.argv[1:])
