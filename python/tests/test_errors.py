"""Bad input raises the named Python exception carrying the C++ message: never a crash, never a
silent reinterpretation."""

import numpy as np
import pytest

import lookaround
from conftest import needs


@pytest.mark.parametrize("action", [25, -1, 1000])
def test_bad_action_values(data, action):
    env = lookaround.LookAroundEnv(data)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=rf"action {action} outside \[0, 25\)"):
        env.step(action)


@pytest.mark.parametrize("action", [1.5, "3", None, np.float32(2)])
def test_actions_that_are_not_integers(data, action):
    env = lookaround.LookAroundEnv(data)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be an integer"):
        env.step(action)


def test_bad_vec_actions(data):
    vec = lookaround.VecEnv(data, batch=3)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2,\), expected \(3,\)"):
        vec.step(np.zeros(2, dtype=np.int64))
    with pytest.raises(ValueError, match="dtype float64, expected integers"):
        vec.step(np.zeros(3))
    with pytest.raises(ValueError, match="action 30 of member 1"):
        vec.step(np.array([0, 30, 0]))


def test_wrong_shapes_and_dtypes(model, checkpoint):
    pro = np.zeros((1, 3), dtype=np.float32)
    with pytest.raises(ValueError, match=r"views has shape \(1, 3, 16, 16\)"):
        model.step(np.zeros((1, 3, 16, 16), dtype=np.float32), pro, t=0)
    with pytest.raises(ValueError, match="views has dtype float64, expected float32"):
        model.step(np.zeros((1, 3, 32, 32)), pro, t=0)
    with pytest.raises(ValueError, match="views must be a numpy array"):
        model.step([[0.0]], pro, t=0)
    with pytest.raises(ValueError, match="proprioception holds 2 rows for 1 views"):
        model.step(np.zeros((1, 3, 32, 32), dtype=np.float32), np.zeros((2, 3)), t=0)
    with pytest.raises(ValueError, match=r"state arrays have shape \(1, 128\)"):
        z = np.zeros((1, 128), dtype=np.float32)
        model.step(np.zeros((1, 3, 32, 32), dtype=np.float32), pro, t=0, state=(z, z))
    agent = lookaround.Agent.load(checkpoint)
    with pytest.raises(ValueError, match=r"view has shape \(1, 32, 32\)"):
        agent.act(np.zeros((1, 32, 32), dtype=np.uint8), (0, 0, 0))
    with pytest.raises(ValueError, match="view has dtype int16"):
        agent.act(np.zeros((3, 32, 32), dtype=np.int16), (0, 0, 0))
    with pytest.raises(ValueError, match="proprioception must be 3 numbers"):
        agent.act(np.zeros((3, 32, 32), dtype=np.uint8), (0, 0))
    with pytest.raises(ValueError, match="not a grid step"):
        agent.act(np.zeros((3, 32, 32), dtype=np.uint8), (0.5, 0, 0))


def test_missing_files(tmp_path):
    missing = tmp_path / "nothing.lkd"
    with pytest.raises(FileNotFoundError, match="no such file"):
        lookaround.load(missing)
    with pytest.raises(FileNotFoundError, match="no such file"):
        lookaround.load(missing, geometry="sun360")
    with pytest.raises(FileNotFoundError, match="Model.load: no such file"):
        lookaround.Model.load(tmp_path / "none.ckpt")
    with pytest.raises(FileNotFoundError):
        lookaround.Agent.load(tmp_path / "none.ckpt", geometry="sun360")


@needs("modelnet", "sun360_16")
def test_files_of_another_geometry(data_file, checkpoint, data, tmp_path):
    with pytest.raises(ValueError, match="geometry mismatch: expected .N, M, C, H, W. = .6, 10"):
        lookaround.load(data_file, geometry="modelnet")
    with pytest.raises(ValueError, match="not for the modelnet geometry"):
        lookaround.Model.load(checkpoint, geometry="modelnet")
    small = lookaround.scenes(train=1, val=0, test=0, seed=1, geometry="sun360_16")
    with pytest.raises(ValueError, match="the model is for the sun360 geometry, the data for "
                                         "sun360_16"):
        lookaround.LookAroundEnv(small, model=lookaround.Model.load(checkpoint))


def test_corrupt_files(tmp_path):
    bad = tmp_path / "bad.lkd"
    bad.write_bytes(b"LKARDATA" + b"\x01\x00")
    with pytest.raises(RuntimeError, match="truncated"):
        lookaround.load(bad, geometry="sun360")
    junk = tmp_path / "junk.ckpt"
    junk.write_bytes(b"not a checkpoint at all")
    with pytest.raises((RuntimeError, ValueError)):
        lookaround.Model.load(junk, geometry="sun360")


def test_bad_arguments(data):
    with pytest.raises(ValueError, match="no split named 'dev'"):
        lookaround.LookAroundEnv(data, split="dev")
    with pytest.raises(ValueError, match="glimpses must be >= 1"):
        lookaround.LookAroundEnv(data, glimpses=0)
    with pytest.raises(ValueError, match="pass model="):
        lookaround.LookAroundEnv(data, reward="error_reduction")
    with pytest.raises(ValueError, match="reward must be"):
        lookaround.VecEnv(data, reward="bogus")
    env = lookaround.LookAroundEnv(data)
    with pytest.raises(ValueError, match="outside the viewgrid"):
        env.reset(options={"viewgrid": 0, "start": (4, 0)})
    with pytest.raises(ValueError, match="viewgrid 99 outside the split's 16"):
        env.reset(options={"viewgrid": 99})
    with pytest.raises(ValueError, match="geometry 'cube'"):
        lookaround.scenes(geometry="cube")


def test_headers_of_another_geometry(tmp_path):
    """Files whose headers name the modelnet geometry, refused by any build's sun360 classes."""
    import struct
    lkd = tmp_path / "objects.lkd"
    lkd.write_bytes(b"LKARDATA" + struct.pack("<I5Id", 1, 6, 10, 1, 32, 32, 20.0))
    with pytest.raises(ValueError, match=r"geometry mismatch: expected \(N, M, C, H, W\) = "
                                         r"\(4, 8, 3, 32, 32\), found \(N, M, C, H, W\) = \(6, 10, 1, 32, 32\)"):
        lookaround.load(lkd, geometry="sun360")
    ckpt = tmp_path / "objects.ckpt"
    ckpt.write_bytes(b"LKCKPT01" + struct.pack("<I7I", 1, 6, 10, 1, 32, 32, 25, 4))
    with pytest.raises(ValueError, match="was written for 6x10 views of 1x32x32, 25 actions, "
                                         "4-byte scalars, not for the sun360 geometry"):
        lookaround.Model.load(ckpt, geometry="sun360")
    if "modelnet" in lookaround.geometries:  # its header fits modelnet; the rest is missing
        with pytest.raises(RuntimeError, match="truncated"):
            lookaround.Agent.load(ckpt)
    else:
        with pytest.raises(ValueError, match="fits none of the built geometries"):
            lookaround.Agent.load(ckpt)
