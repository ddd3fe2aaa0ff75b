"""The Python module's overhead, side by side with the C++ it wraps (a benchmark, not a test):
LookAroundEnv.step against the C++ step + glimpse + proprioception it wraps (target: at most
5 us more), and VecEnv(batch=64).step against the same C++ loop over the batch (target: within
10 % of its throughput). No model: the environment alone, where the overhead weighs most.

    PYTHONPATH=build/python python3 python/bench/bench_env.py [--model CKPT] [--rounds 5]
"""

import argparse
import time

import numpy as np

import lookaround

p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
p.add_argument("--rounds", type=int, default=5)
p.add_argument("--episodes", type=int, default=20000)
p.add_argument("--model", help="also time VecEnv stepping a completion model (the reward)")
args = p.parse_args()

data = lookaround.scenes(train=64, val=0, test=0, seed=1)


def single_python(env, episodes):
    rng = np.random.default_rng(0)
    acts = [int(a) for a in rng.integers(0, 25, 3 * episodes)]
    spent, k = 0.0, 0
    for _ in range(episodes):
        env.reset()
        t0 = time.perf_counter()
        for _ in range(3):
            env.step(acts[k])
            k += 1
        spent += time.perf_counter() - t0
    return spent / (3 * episodes)


def vec_python(vec, iterations):
    rng = np.random.default_rng(0)
    acts = rng.integers(0, 25, (iterations, vec.num_envs))
    vec.reset()
    t0 = time.perf_counter()
    for k in range(iterations):
        vec.step(acts[k])
    return (time.perf_counter() - t0) / iterations


# Python and C++ alternate in short chunks, so a busy host slows both alike; the median and the
# best chunk are printed.
env = lookaround.LookAroundEnv(data, glimpses=4)
print("LookAroundEnv.step (sun360, no model), microseconds per step "
      "(median / best of chunks of 500 episodes):")
print("round  python       C++ it wraps  overhead")
for r in range(args.rounds):
    py, cpp = [], []
    for _ in range(max(1, args.episodes // 500)):
        py.append(single_python(env, 500))
        cpp.append(env._time_core_steps(500))
    over = np.subtract(py, cpp)
    print(f"{r + 1:5d}  {np.median(py) * 1e6:5.2f} / {min(py) * 1e6:4.2f}  "
          f"{np.median(cpp) * 1e6:5.2f} / {min(cpp) * 1e6:4.2f}  "
          f"{np.median(over) * 1e6:5.2f} / {(min(py) - min(cpp)) * 1e6:4.2f}")


def vec_rounds(vec, steps, chunks, label):
    print(f"\n{label}, steps per second (median of {chunks} chunks of {steps} steps):")
    print("round  python  C++ loop  python / C++")
    for r in range(args.rounds):
        py, cpp = [], []
        for _ in range(chunks):
            py.append(vec_python(vec, steps))
            cpp.append(vec._time_core_steps(steps))
        ratio = np.median(np.divide(cpp, py))
        print(f"{r + 1:5d}  {1 / np.median(py):6.1f}  {1 / np.median(cpp):8.1f}  {ratio:12.3f}")


for copy in (True, False):
    vec = lookaround.VecEnv(data, batch=64, glimpses=4, copy=copy)
    vec_rounds(vec, 100, 10, f"VecEnv(batch=64, copy={copy}).step (no model)")

if args.model:
    model = lookaround.Model.load(args.model)
    vec = lookaround.VecEnv(data, batch=64, glimpses=4, model=model)
    vec_rounds(vec, 8, 3, "VecEnv(batch=64, model).step")
