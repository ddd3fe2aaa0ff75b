"""LookAroundEnv and VecEnv: Gymnasium's reset / step signatures and spaces, the episode's
bookkeeping, autoreset, and the reward scored by the completion model."""

import numpy as np
import pytest

import lookaround
from conftest import rng_actions


def test_reset_and_step_signatures(data):
    env = lookaround.LookAroundEnv(data, glimpses=4, seed=0)
    obs, info = env.reset(seed=1)
    assert set(obs) == {"view", "proprioception", "t"}
    assert obs["view"].shape == (3, 32, 32) and obs["view"].dtype == np.float32
    assert obs["proprioception"].dtype == np.float32 and obs["t"] == 0
    assert list(obs["proprioception"][:2]) == [0, 0]
    assert set(info) == {"viewgrid", "position", "start", "seen"}
    assert info["seen"].shape == (4, 8) and info["seen"].sum() == 1
    assert info["seen"][info["position"]]
    for t in range(1, 4):
        obs, reward, terminated, truncated, info = env.step(12)  # 12: no motion
        assert isinstance(reward, float) and reward == 0.0  # no model: no reward
        assert terminated == (t == 3) and truncated is False and obs["t"] == t
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)


def test_spaces(data):
    env = lookaround.LookAroundEnv(data, glimpses=5)
    assert env.action_space.n == 25 and env.action_space.contains(24)
    assert not env.action_space.contains(25)
    space = env.observation_space
    assert space["view"].shape == (3, 32, 32) and space["view"].dtype == np.float32
    assert space["proprioception"].shape == (3,) and space["t"].n == 5
    obs, _ = env.reset(seed=0)
    assert space["view"].contains(obs["view"])  # preprocessed into [-1, 1]
    vec = lookaround.VecEnv(data, batch=3)
    assert vec.single_action_space.n == 25 and vec.action_space.shape == (3,)
    assert vec.observation_space["view"].shape == (3, 3, 32, 32)


def test_view_is_the_preprocessed_viewgrid_view(data):
    env = lookaround.LookAroundEnv(data, seed=0)
    obs, info = env.reset(seed=5)
    e, a = info["position"]
    raw = data.viewgrids("train")[info["viewgrid"], e, a].astype(np.float64)
    mean = np.asarray(data.mean).reshape(3, 1, 1)
    assert np.allclose(obs["view"], (raw - mean) / 255.0, atol=1e-6)
    obs2, _ = env.reset(options={"viewgrid": 2, "start": (0, 7)})
    raw = data.viewgrids("train")[2, 0, 7].astype(np.float64)
    assert np.allclose(obs2["view"], (raw - mean) / 255.0, atol=1e-6)
    assert not np.shares_memory(obs["view"], obs2["view"])  # each step's obs is its own


def test_motions_clamp_at_the_poles_and_wrap_in_azimuth(data):
    env = lookaround.LookAroundEnv(data, glimpses=3)
    env.reset(options={"viewgrid": 0, "start": (3, 7)})
    obs, _, _, _, info = env.step(lookaround.action_index(2, 2))
    assert info["position"] == (3, 1)  # elevation clamped, azimuth wrapped
    assert list(obs["proprioception"]) == [0, 2, 3]  # realized motion, absolute elevation
    assert info["seen"].sum() == 2


def test_seeded_episodes_repeat(data):
    def run(seed):
        env = lookaround.LookAroundEnv(data, seed=123)
        obs, info = env.reset(seed=seed)
        out = [(info["viewgrid"], info["position"])]
        for a in rng_actions(seed, 3):
            obs, _, _, _, info = env.step(a)
            out.append(info["position"])
        return out
    assert run(4) == run(4)
    assert run(4) != run(5)


def test_rewards_score_the_models_error_reduction(data, model):
    env = lookaround.LookAroundEnv(data, model=model, seed=0)  # reward: error_reduction
    _, info = env.reset(seed=2)
    errors, rewards = [info["error"]], []
    for a in rng_actions(2, 3):
        _, r, _, _, info = env.step(a)
        errors.append(info["error"])
        rewards.append(r)
    assert all(e > 0 for e in errors)
    assert np.allclose(rewards, np.array(errors[:-1]) - np.array(errors[1:]), atol=1e-7)
    final = lookaround.LookAroundEnv(data, model=model, reward="final_error", seed=0)
    final.reset(seed=2)
    got = [final.step(a)[1] for a in rng_actions(2, 3)]
    assert got[:2] == [0.0, 0.0] and got[2] == pytest.approx(-errors[-1], abs=1e-7)
    assert env.prediction().shape == (4, 8, 3, 32, 32)


def test_vec_env_steps_the_batch_and_autoresets(data, model):
    vec = lookaround.VecEnv(data, batch=5, glimpses=3, seed=7, model=model)
    obs, info = vec.reset(seed=7)
    assert obs["view"].shape == (5, 3, 32, 32) and obs["t"].tolist() == [0] * 5
    assert info["viewgrid"].shape == (5,) and info["error"].shape == (5,)
    actions = np.array([0, 6, 12, 18, 24])
    obs, rew, term, trunc, info2 = vec.step(actions)
    assert rew.shape == (5,) and rew.dtype == np.float64 and not term.any() and not trunc.any()
    assert np.allclose(rew, info["error"] - info2["error"], atol=1e-7)
    assert (info2["seen"].sum(axis=(1, 2)) >= 1).all()
    obs, rew, term, trunc, _ = vec.step(actions)
    assert term.all() and obs["t"].tolist() == [2] * 5
    obs, rew, term, _, info3 = vec.step(actions)  # next-step autoreset: a new episode
    assert obs["t"].tolist() == [0] * 5 and not term.any() and (rew == 0).all()
    assert (info3["seen"].sum(axis=(1, 2)) == 1).all()


def test_vec_env_members_match_single_envs(data):
    vec = lookaround.VecEnv(data, batch=2, glimpses=3)
    starts = [(1, 2), (3, 5)]
    obs, _ = vec.reset(options={"viewgrids": [4, 9], "starts": starts})
    acts = [np.array([3, 21]), np.array([24, 0])]
    views = [obs["view"]]
    for a in acts:
        views.append(vec.step(a)[0]["view"])
    for k in range(2):
        env = lookaround.LookAroundEnv(data, glimpses=3)
        o, _ = env.reset(options={"viewgrid": [4, 9][k], "start": starts[k]})
        assert np.array_equal(o["view"], views[0][k])
        for t, a in enumerate(acts):
            o = env.step(int(a[k]))[0]
            assert np.array_equal(o["view"], views[t + 1][k])


def test_vec_env_without_copies_reuses_one_buffer(data):
    vec = lookaround.VecEnv(data, batch=2, copy=False)
    a, _ = vec.reset(seed=0)
    b = vec.step(np.zeros(2, dtype=np.int64))[0]
    assert np.shares_memory(a["view"], b["view"])
