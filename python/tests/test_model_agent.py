"""Model.load / model.step and Agent.load / reset / act."""

import numpy as np
import pytest

import lookaround


def test_model_load_reads_the_checkpoint_and_its_variant(model, data):
    assert model.geometry == "sun360" and model.format == "lookaround checkpoint"
    assert model.metadata["pole_prior"] == "2"
    assert np.allclose(model.mean, data.mean)


def test_model_step_outputs(model, data):
    env = lookaround.LookAroundEnv(data, model=model, seed=0)
    obs, info = env.reset(seed=3)
    out = model.step(obs["view"][None], obs["proprioception"][None], t=0)
    assert out["reconstruction"].shape == (1, 4, 8, 3, 32, 32)
    assert out["probabilities"].shape == (1, 25)
    assert out["probabilities"].sum() == pytest.approx(1.0, abs=1e-5)
    assert out["value"].shape == (1,) and np.isfinite(out["value"]).all()
    h, c = out["state"]
    assert h.shape == (1, 256) and c.shape == (1, 256)
    # The env ran the same model on the same glimpse: the same prediction.
    assert np.array_equal(out["reconstruction"][0], env.prediction())
    # The state carries the episode: the second glimpse from it matches the env's.
    obs2, _, _, _, _ = env.step(7)
    two = model.step(obs2["view"][None], obs2["proprioception"][None], t=1, state=out["state"])
    assert np.array_equal(two["reconstruction"][0], env.prediction())
    fresh = model.step(obs2["view"][None], obs2["proprioception"][None], t=1)
    assert not np.array_equal(fresh["reconstruction"], two["reconstruction"])


def test_model_step_takes_raw_bytes_and_batches(model, data):
    raw = data.viewgrids("train")[:2, 1, 3]  # (2, 3, 32, 32) uint8
    pro = np.array([[0, 0, 1], [0, 0, 1]], dtype=np.float32)
    a = model.step(raw, pro, t=0, decode=False)
    assert "reconstruction" not in a and a["probabilities"].shape == (2, 25)
    pre = ((raw - np.asarray(model.mean).reshape(1, 3, 1, 1)) / 255.0).astype(np.float32)
    b = model.step(pre, pro, t=0, decode=False)
    assert np.allclose(a["probabilities"], b["probabilities"], atol=1e-6)


def test_agent_acts_greedily_and_resets(checkpoint, data):
    agent = lookaround.Agent.load(checkpoint)
    assert agent.geometry == "sun360"
    view = data.viewgrids("test")[0, 2, 4]
    first = [agent.act(view, (0, 0, 2)) for _ in range(3)]
    assert all(0 <= a < 25 for a in first) and agent.glimpses == 3
    p = agent.probabilities()
    assert p.shape == (25,) and p.sum() == pytest.approx(1.0, abs=1e-5)
    assert agent.prediction().shape == (4, 8, 3, 32, 32)
    agent.reset()
    assert agent.glimpses == 0
    assert [agent.act(view, (0, 0, 2)) for _ in range(3)] == first
    # Greedy is the most probable action, with the pole prior applied.
    agent.reset()
    a = agent.act(view, np.array([0, 0, 2]))
    assert a == int(np.argmax(agent.probabilities()))


def test_agent_from_a_loaded_model(model, data):
    agent = lookaround.Agent(model, seed=3)
    view = data.viewgrids("test")[1, 0, 0]
    assert 0 <= agent.act(view, (0, 0, 0), greedy=False) < 25


def test_model_load_reads_safetensors(checkpoint, workdir, model, data):
    """The checkpoint exported by adapters::export_safetensors loads to the same model."""
    import subprocess
    from conftest import reference
    path = workdir / "init.safetensors"
    try:
        reference("safetensors", checkpoint, path)
    except subprocess.CalledProcessError as e:
        if e.returncode == 77:
            pytest.skip("built without LOOKAROUND_WITH_SAFETENSORS")
        raise
    st = lookaround.Model.load(path)
    assert st.format == "safetensors" and st.geometry == "sun360"
    assert st.mean == model.mean and st.metadata["pole_prior"] == "2"
    env = lookaround.LookAroundEnv(data, seed=0)
    obs, _ = env.reset(seed=4)
    a = model.step(obs["view"][None], obs["proprioception"][None], t=0)
    b = st.step(obs["view"][None], obs["proprioception"][None], t=0)
    for key in ("reconstruction", "probabilities", "value"):
        assert np.array_equal(a[key], b[key])
    agent = lookaround.Agent.load(path)
    assert 0 <= agent.act(obs["view"], obs["proprioception"]) < 25
