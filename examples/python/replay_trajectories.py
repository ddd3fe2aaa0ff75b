"""Replays a run folder's trajectories.json through lookaround.Agent: every recorded test
episode's views are fed to the run's trained agent, whose greedy motions are compared with the
recorded ones (the same policy in C++ and from Python: they agree).

    PYTHONPATH=build/python python3 examples/python/replay_trajectories.py runs/sun360 \
        --train 64 --val 16 --test 8      # the sizes and seed the run's procedural data had
"""

import argparse
import json
import os

import lookaround

p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
p.add_argument("run", help="run folder of lookaround_sun360 (or lookaround_modelnet with --data)")
p.add_argument("--method", default="lookaround")
p.add_argument("--checkpoint", help="default: <run>/lookaround_best.ckpt")
p.add_argument("--data", help="the run's --data file; default: its procedural scenes")
p.add_argument("--train", type=int, default=1024)
p.add_argument("--val", type=int, default=64)
p.add_argument("--test", type=int, default=128)
p.add_argument("--seed", type=int, default=1)
args = p.parse_args()

traj = json.load(open(os.path.join(args.run, "trajectories.json")))
agent = lookaround.Agent.load(args.checkpoint or os.path.join(args.run, "lookaround_best.ckpt"))
data = lookaround.load(args.data) if args.data else lookaround.scenes(
    args.train, args.val, args.test, args.seed, geometry=agent.geometry)
test = data.viewgrids("test")
episodes = traj["methods"][args.method]["episodes"]
same = steps = 0
for ep in episodes:
    agent.reset()
    views, motions = ep["views"], ep["motions"]
    for t, (d_elev, d_azim) in enumerate(motions):
        e, a = views[t]
        moved = (0, 0) if t == 0 else (views[t][0] - views[t - 1][0], motions[t - 1][1])
        action = agent.act(test[ep["viewgrid"], e, a], (*moved, e))
        same += action == lookaround.action_index(d_elev, d_azim)
        steps += 1
print(f"{args.method}: the agent chose the recorded motion on {same} of {steps} steps "
      f"({len(episodes)} episodes); recorded error after the last glimpse "
      f"{sum(ep['error'][-1] for ep in episodes) / len(episodes):.3f} x 1e-3")
