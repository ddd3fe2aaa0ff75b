#!/usr/bin/env python3
"""What each kind of glimpse buys, from a run folder's trajectories.json: per method, glimpses
2..T split into new views (never seen in the episode), stays (the view just before) and returns
(an earlier view that is not the one just before), each kind's share and mean error reduction
(error before the glimpse minus error after, x the file's error scale), and the same for new
views by whether the motion turned in azimuth. A return that reduces the error about as much as a
new view says the model gains from the second look (its LSTM reads the view again); one that
reduces it little is a wasted glimpse.

usage: python3 scripts/glimpse_gains.py RUN_FOLDER [--by-t]
"""
import json
import pathlib
import sys


def gains(episodes, by_t=False):
    kinds = {}
    for e in episodes:
        views = [tuple(v) for v in e["views"]]
        err = e["error"]
        for t in range(1, len(views)):
            if views[t] == views[t - 1]:
                kind = "stay"
            elif views[t] in views[: t - 1]:
                kind = "return"
            elif views[t][1] != views[t - 1][1]:
                kind = "new, turned"
            else:
                kind = "new, same azimuth"
            if by_t:
                kind = "t=%d %s" % (t + 1, kind)
            n, s = kinds.get(kind, (0, 0.0))
            kinds[kind] = (n + 1, s + err[t - 1] - err[t])
    return kinds


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    if len(args) != 1 or "-h" in argv or "--help" in argv:
        print(__doc__.strip())
        return 0 if ("-h" in argv or "--help" in argv) else 2
    path = pathlib.Path(args[0]) / "trajectories.json"
    try:
        methods = json.loads(path.read_text())["methods"]
    except (OSError, ValueError, KeyError) as e:
        print("%s: cannot read trajectories (%s)" % (path, e), file=sys.stderr)
        return 1
    print("| method | glimpse | share | mean error reduction |")
    print("|---|---|---:|---:|")
    for name, m in methods.items():
        if m.get("glimpses", 1) < 2:
            continue
        k = gains(m["episodes"], "--by-t" in argv)
        total = sum(n for n, _ in k.values())
        for kind in sorted(k):
            n, s = k[kind]
            print("| %s | %s | %.1f %% | %.3f |" % (name, kind, 100.0 * n / total, s / n))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
