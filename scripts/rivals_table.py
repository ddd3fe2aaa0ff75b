#!/usr/bin/env python3
"""The 2019 network and the masked-autoencoder rival under one protocol (docs/results.md's rivals
table): per dataset, model and method, the test error x1000 and the adversarial-start error
(mean and standard deviation over the seeds), the error as RMSE on a 0-255 scale (the rivals'
metric, 255 * sqrt(MSE), for orientation only: their data and splits differ), every transfer
column, and the seconds of training the row's model took (its stages' wall time, the shared
one-view stage included; a heuristic on rnd-actions' model counts rnd-actions'; lookaround
counts the share of rnd-actions' epochs it branches off after, the random-motion warm-up).

Each FOLDER is a run folder or a `--seeds` folder (seed_<s>/ inside, each seed counted once);
give one `--runs NAME 2019-FOLDER MAE-FOLDER` per dataset.

usage: python3 scripts/rivals_table.py --runs scenes F2019 FMAE [--runs objects F2019 FMAE]
"""
import json
import math
import pathlib
import sys

ROWS = {"2019": ["rnd-actions", "peek-saliency", "lookaround"],
        "mae": ["rnd-actions", "attention-entropy", "lookaround"]}
# The stages whose wall time a row's model took (beyond one-view, which every row shares).
OWN_STAGE = {"rnd-actions": ["rnd-actions"], "peek-saliency": ["rnd-actions"],
             "attention-entropy": ["rnd-actions"], "lookaround": ["lookaround"]}


def runs(folder):
    folder = pathlib.Path(folder)
    seeds = sorted(folder.glob("seed_*/results.json"))
    return [p.parent for p in seeds] if seeds else [folder]


def mean_sd(values):
    """Mean, sample sd and count of the values given (None: that run has no such figure)."""
    values = [v for v in values if v is not None]
    if not values:
        return None, None, 0
    m = sum(values) / len(values)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else 0
    return m, sd, len(values)


def one_run(run, methods):
    results = json.loads((run / "results.json").read_text())["methods"]
    record = json.loads((run / "run.json").read_text())
    seconds = record["stage_seconds"]
    transfer_file = run / "transfer.json"
    transfer = {}
    if transfer_file.exists():
        for m in json.loads(transfer_file.read_text())["methods"]:
            transfer[m["name"]] = {k: v for k, v in m["scores"].items() if not k.endswith("_sem")}
    settings = record["settings"]
    # lookaround branches off rnd-actions after its shared warm-up epochs: their share counts.
    shared = seconds.get("rnd-actions", 0) * settings["warmup_epochs"] / max(1, settings["rnd_epochs"])
    out = {}
    for m in methods:
        if m not in results:
            raise SystemExit(f"{run}: results.json has no row '{m}'")
        out[m] = {"error": results[m]["average"], "adversarial": results[m]["adversarial"],
                  "seconds": seconds.get("one-view", 0) + sum(seconds.get(s, 0)
                                                              for s in OWN_STAGE[m]) +
                  (shared if m == "lookaround" else 0),
                  "transfer": transfer.get(m, {}),
                  "seed": record["settings"]["train.seed"],
                  "model": record["settings"].get("completion_model", "\"2019\"").strip('"')}
    return out


def fmt(m, sd, n, digits=2):
    if m is None:
        return "-"
    if n == 1:
        return f"{m:.{digits}f} (1 run)"
    return f"{m:.{digits}f} ± {sd:.{digits}f}"


def table(name, folders):
    lines = []
    columns = None
    body = []
    for model, folder in zip(("2019", "mae"), folders):
        per_run = [one_run(r, ROWS[model]) for r in runs(folder)]
        for r in per_run:
            got = next(iter(r.values()))["model"]
            if got != model:
                raise SystemExit(f"{folder}: its runs trained the '{got}' model, not '{model}'")
        seeds = sorted({next(iter(r.values()))["seed"] for r in per_run})
        for m in ROWS[model]:
            rows = [r[m] for r in per_run]
            keys = sorted({k for row in rows for k in row["transfer"]})
            if columns is None:
                columns = keys
            e = mean_sd([x["error"] for x in rows])
            a = mean_sd([x["adversarial"] for x in rows])
            rmse = 255 * math.sqrt(e[0] / 1000)
            t = [fmt(*mean_sd([x["transfer"].get(k) for x in rows])) for k in columns]
            s = mean_sd([x["seconds"] for x in rows])
            body.append(f"| {model} | {m} | {fmt(*e)} | {fmt(*a)} | {rmse:.1f} | " +
                        " | ".join(t) + f" | {s[0]:.0f} | {','.join(map(str, seeds))} |")
    columns = columns or []
    lines.append(f"**{name}**\n")
    lines.append("| model | method | error x1000 | adversarial x1000 | RMSE 0-255 | " +
                 " | ".join(columns) + " | training s | seeds |")
    lines.append("|" + "---|" * (7 + len(columns)))
    lines += body
    return "\n".join(lines)


def main(argv):
    pairs = []
    k = 0
    while k < len(argv):
        if argv[k] == "--runs" and k + 3 < len(argv):
            pairs.append((argv[k + 1], argv[k + 2:k + 4]))
            k += 4
        else:
            raise SystemExit(__doc__)
    if not pairs:
        raise SystemExit(__doc__)
    for name, folders in pairs:
        print(table(name, folders))
        print()


if __name__ == "__main__":
    main(sys.argv[1:])
