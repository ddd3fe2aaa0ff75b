#!/usr/bin/env python3
"""How often each method's glimpses land on a view it has already seen, from a run folder's
trajectories.json (written by lookaround_sun360 / lookaround_modelnet): per method, the share of
glimpses 2..T on the previous view (a motion that stayed, e.g. clamped at an elevation
boundary), on an earlier one (a return), and the mean number of distinct views per episode.

usage: python3 scripts/trajectory_revisits.py RUN_FOLDER [RUN_FOLDER ...]
"""
import json
import pathlib
import sys


def revisits(episodes):
    stayed = returned = later = distinct = 0
    for e in episodes:
        views = [tuple(v) for v in e["views"]]
        distinct += len(set(views))
        for t in range(1, len(views)):
            later += 1
            if views[t] == views[t - 1]:
                stayed += 1
            elif views[t] in views[: t - 1]:
                returned += 1
    n = max(1, later)
    return stayed / n, returned / n, distinct / max(1, len(episodes))


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(argv) >= 2 else 2
    for folder in argv[1:]:
        path = pathlib.Path(folder) / "trajectories.json"
        try:
            methods = json.loads(path.read_text())["methods"]
        except (OSError, ValueError, KeyError) as e:
            print("%s: cannot read trajectories (%s)" % (path, e), file=sys.stderr)
            return 1
        print("%s:" % folder)
        print("  %-24s %9s %9s %9s" % ("method", "stayed", "returned", "distinct"))
        for name, m in methods.items():
            if m.get("glimpses", 1) < 2:
                continue
            stayed, returned, distinct = revisits(m["episodes"])
            print("  %-24s %8.1f%% %8.1f%% %9.2f" % (name, 100 * stayed, 100 * returned, distinct))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
