"""run_experiment (the sun360 program's protocol in-process) and the equivalence acceptance
points: a seeded episode and Agent.act against the C++ library's own loops, and a C++ run's
trajectories.json replayed through VecEnv."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import lookaround
from conftest import reference, rng_actions

QUICK = ["--quick", "--no-sidekicks", "--no-transfer", "--eval-starts", "random", "--quiet",
         "--threads", "2"]


needs_experiments = pytest.mark.skipif(not lookaround._core.has_experiments,
                                       reason="a build without run_experiment")


@pytest.fixture(scope="module")
def run(data_file, workdir):
    if not lookaround._core.has_experiments:
        pytest.skip("this build of the module has no experiments")
    out = workdir / "run"
    return lookaround.run_experiment("sun360", [*QUICK, "--data", data_file, "--out", out])


def test_run_experiment_returns_the_results(run):
    folder = run["run_folder"]
    on_disk = json.load(open(os.path.join(folder, "results.json")))
    assert {k: v for k, v in run.items() if k != "run_folder"} == on_disk
    text = json.dumps(on_disk)
    for method in ("one-view", "rnd-actions", "lookaround"):
        assert method in text
    assert os.path.exists(os.path.join(folder, "lookaround_best.ckpt"))


@needs_experiments
def test_run_experiment_releases_the_gil(data_file, tmp_path):
    import threading
    done = []
    worker = threading.Thread(target=lambda: done.append(lookaround.run_experiment(
        "sun360", [*QUICK, "--data", str(data_file), "--out", str(tmp_path / "r")])))
    worker.start()
    ticks = 0
    while worker.is_alive():  # Python runs beside the experiment
        time.sleep(0.01)
        ticks += 1
    worker.join()
    assert done and done[0]["run_folder"] == str(tmp_path / "r")
    assert ticks > 20


@needs_experiments
def test_bad_flags_raise_with_clis_message():
    with pytest.raises(ValueError, match="--no-such-flag"):
        lookaround.run_experiment("sun360", ["--no-such-flag"])
    with pytest.raises(ValueError, match="no experiment named 'cube'"):
        lookaround.run_experiment("cube", [])


@needs_experiments
def test_bad_data_raises_the_programs_error(tmp_path):
    with pytest.raises(RuntimeError, match="cannot open"):
        lookaround.run_experiment("sun360", [*QUICK, "--data", str(tmp_path / "none.lkd"),
                                             "--out", str(tmp_path / "r")])


@pytest.mark.parametrize("memorize", [False, True])
def test_a_seeded_episode_equals_the_cpp_environment(data, data_file, checkpoint, memorize):
    model = lookaround.Model.load(checkpoint)
    env = lookaround.LookAroundEnv(data, split="val", glimpses=5, seed=11, model=model,
                                   memorize=memorize)
    obs, info = env.reset(seed=11)
    actions = rng_actions(11, 4)
    views, positions, errors, rewards = [obs["view"]], [], [info["error"]], []
    positions.append((*info["position"], *obs["proprioception"].astype(int)))
    for a in actions:
        obs, r, _, _, info = env.step(a)
        views.append(obs["view"])
        positions.append((*info["position"], *obs["proprioception"].astype(int)))
        errors.append(info["error"])
        rewards.append(r)
    e, a = info["start"]
    ref = reference("episode", data_file, "val", checkpoint, info["viewgrid"], e, a,
                    ",".join(map(str, actions)), int(memorize))
    assert np.array_equal(np.array(views), np.array(ref["views"], dtype=np.float32).reshape(
        5, 3, 32, 32))
    assert [list(p) for p in positions] == ref["positions"]
    assert np.array_equal(np.float32(errors), np.float32(ref["errors"]))
    assert np.array_equal(np.float32(rewards), np.float32(ref["error_reduction"]))
    final = lookaround.LookAroundEnv(data, split="val", glimpses=5, seed=11, model=model,
                                     reward="final_error", memorize=memorize)
    final.reset(seed=11)
    got = [final.step(a)[1] for a in actions]
    assert np.array_equal(np.float32(got), np.float32(ref["final_error"]))


def test_agent_act_equals_the_cpp_agent(run, data, data_file):
    ckpt = os.path.join(run["run_folder"], "lookaround_best.ckpt")
    agent = lookaround.Agent.load(ckpt)
    env = lookaround.LookAroundEnv(data, split="test", glimpses=6)
    for viewgrid, start in [(0, (1, 3)), (2, (3, 0)), (1, (0, 6))]:
        agent.reset()
        obs, info = env.reset(options={"viewgrid": viewgrid, "start": start})
        raw = data.viewgrids("test")[viewgrid]
        actions = []
        for t in range(5):
            e, a = info["position"]
            actions.append(agent.act(raw[e, a], obs["proprioception"]))
            obs, _, _, _, info = env.step(actions[-1])
        ref = reference("agent", data_file, "test", ckpt, viewgrid, *start, 6)
        assert actions == ref["actions"]


def test_replaying_trajectories_gives_the_runs_errors(run, data):
    folder = run["run_folder"]
    traj = json.load(open(os.path.join(folder, "trajectories.json")))
    model = lookaround.Model.load(os.path.join(folder, "lookaround_best.ckpt"))
    scale = traj["error_scale"]
    checked = 0
    for method in ("lookaround", "rnd-actions"):
        m = traj["methods"][method]
        episodes = m["episodes"]
        if method == "rnd-actions":  # the rnd-actions model's own errors
            model = lookaround.Model.load(os.path.join(folder, "rnd_actions_best.ckpt"))
        vec = lookaround.VecEnv(data, batch=len(episodes), split="test", glimpses=m["glimpses"],
                                model=model, memorize=True)
        _, info = vec.reset(options={"viewgrids": [e["viewgrid"] for e in episodes],
                                     "starts": [tuple(e["start"]) for e in episodes]})
        errors = [info["error"]]
        for t in range(m["glimpses"] - 1):
            acts = np.array([lookaround.action_index(*e["motions"][t]) for e in episodes])
            _, _, _, _, info = vec.step(acts)
            assert info["position"].tolist() == [e["views"][t + 1] for e in episodes]
            errors.append(info["error"])
        got = np.array(errors).T  # (episodes, glimpses)
        want = np.array([e["error"] for e in episodes]) / scale
        assert np.abs(got - want).max() <= 1e-6, (method, got, want)
        checked += got.size
    assert checked >= 2 * 3 * 4


@needs_experiments
def test_ctrl_c_stops_a_run_cleanly(data_file, tmp_path):
    script = textwrap.dedent(f"""
        import sys, time, lookaround
        t0 = time.time()
        try:
            lookaround.run_experiment("sun360", ["--quick", "--data", {str(data_file)!r},
                "--out", {str(tmp_path / "r")!r}, "--one-view-epochs", "400", "--threads", "1"])
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            lookaround.scenes(train=1, val=0, test=0, geometry="sun360_16")  # still usable
            print("usable", flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    deadline = time.time() + 120
    # Wait until training runs (its progress lines on stderr), then Ctrl-C.
    while time.time() < deadline and not os.path.exists(tmp_path / "r" / "one_view.csv"):
        time.sleep(0.2)
        if p.poll() is not None:
            break
    time.sleep(1.0)
    sent = time.time()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert "interrupted" in out and "usable" in out, (out, err)
    assert "finished" not in out
    assert time.time() - sent < 30
    assert p.returncode == 0
