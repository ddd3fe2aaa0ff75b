"""lookaround from Python: the C++ environment, completion model, agent and protocol.

C++ computes everything; this package picks the class of the data's geometry and gives the
environments Gymnasium's API shape (reset / step, action_space, observation_space) without a
Gymnasium dependency. See docs/python.md.

    import lookaround
    data = lookaround.scenes(train=64, val=8, test=8, seed=1)
    env = lookaround.LookAroundEnv(data, glimpses=4, seed=0)
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
"""

import json as _json
import os as _os

import numpy as _np

from . import _core
from . import spaces

__all__ = ["scenes", "objects", "load", "from_arrays", "LookAroundEnv", "VecEnv", "Model",
           "Agent", "run_experiment", "action_index", "action_motions", "geometries", "spaces"]

geometries = tuple(_core.geometries)
#: (d_elevation, d_azimuth) of each of the 25 actions, row-major from (-2, -2) to (+2, +2).
action_motions = tuple(tuple(m) for m in _core.action_motions)
_motion_index = {m: a for a, m in enumerate(action_motions)}


def action_index(d_elevation, d_azimuth):
    """The action of a motion (d_elevation, d_azimuth), e.g. from a trajectories.json."""
    try:
        return _motion_index[(int(d_elevation), int(d_azimuth))]
    except KeyError:
        raise ValueError(f"no action moves by ({d_elevation}, {d_azimuth}): each step lies in "
                         "[-2, 2]") from None


def _geometry(name):
    if name not in geometries:
        raise ValueError(f"geometry {name!r} is not built into this module "
                         f"(built: {', '.join(geometries)})")
    return name


def _cls(prefix, geometry):
    return getattr(_core, f"{prefix}_{_geometry(geometry)}")


def scenes(train=64, val=16, test=16, seed=1, *, geometry="sun360", categories=None,
           sun_glow=0.0):
    """Procedural 360-degree scenes (the library's scene generator), split train / val / test."""
    fn = getattr(_core, f"scenes_{_geometry(geometry)}")
    return fn(train, val, test, seed, 6 if categories is None else categories, sun_glow)


def objects(train=64, val=16, test=16, seed=1, *, geometry="modelnet", group="training"):
    """Procedural objects of the training or the held-out categories (grayscale geometries)."""
    fn = getattr(_core, f"objects_{_geometry(geometry)}", None)
    if fn is None:
        raise ValueError(f"objects are grayscale: geometry {geometry!r} has colour views")
    return fn(train, val, test, seed, group)


def _each_geometry(what, path, load, geometry):
    """Loads with the given geometry, or the first built one the file fits."""
    if geometry is not None:
        return load(_geometry(geometry))
    if not _os.path.isfile(path):
        raise FileNotFoundError(f"{what}: no such file: {path}")
    errors = []
    for g in geometries:
        try:
            return load(g)
        except ValueError as e:  # another geometry: try the next
            errors.append(f"{g}: {e}")
    raise ValueError(f"{what}: {path} fits none of the built geometries:\n  " + "\n  ".join(errors))


def load(path, geometry=None):
    """A dataset file: .lkd (native) or .h5 (the published HDF5 layout)."""
    path = _os.fspath(path)
    return _each_geometry("load", path, lambda g: getattr(_core, f"load_{g}")(path), geometry)


def from_arrays(train, val=None, test=None, *, geometry="sun360"):
    """A dataset from uint8 arrays of shape (count, N, M, C, H, W) (copied)."""
    return getattr(_core, f"from_arrays_{_geometry(geometry)}")(train, val, test)


class Model:
    """The completion model. Model.load(path) reads a trainer checkpoint or a safetensors file."""

    @staticmethod
    def load(path, geometry=None):
        path = _os.fspath(path)
        return _each_geometry("Model.load", path, lambda g: _cls("Model", g).load(path), geometry)


class Agent:
    """A trained policy for deployment: reset(), act(view, proprioception) -> action."""

    def __new__(cls, model, seed=1):
        return _cls("Agent", model.geometry)(model, seed)

    @staticmethod
    def load(path, seed=1, geometry=None):
        path = _os.fspath(path)
        return _each_geometry("Agent.load", path, lambda g: _cls("Agent", g).load(path, seed),
                              geometry)


def _check_model(data, model):
    if model is not None and model.geometry != data.geometry:
        raise ValueError(f"the model is for the {model.geometry} geometry, the data for "
                         f"{data.geometry}")


def LookAroundEnv(data, split="train", glimpses=4, seed=0, *, model=None, reward=None,
                  memorize=False):
    """One camera on viewgrids of `data`'s split, with Gymnasium's reset / step.

    obs: {"view": float32 (C, H, W) preprocessed, "proprioception": float32 (d_elev, d_azim,
    elevation), "t": glimpse index from 0}; info: {"viewgrid", "position", "start", "seen"
    (N x M bool), "error" with a model}. With `model`, every glimpse runs the completion model
    and reward="error_reduction" (its default then) scores error_t - error_t+1; "final_error"
    gives -error_T on the last step. memorize pastes seen views into the prediction first (the
    evaluation protocol's errors)."""
    _check_model(data, model)
    return _cls("LookAroundEnv", data.geometry)(data, split, glimpses, seed, model, reward,
                                                memorize)


def VecEnv(data, batch=64, split="train", glimpses=4, seed=0, *, model=None, reward=None,
           memorize=False, copy=True):
    """`batch` cameras stepped in one C++ call; obs, rewards, terminated, truncated and info
    entries are arrays with the batch first. All members end together after `glimpses`; the
    next step resets them (Gymnasium 1.x's next-step autoreset: reward 0, actions ignored).
    copy=False returns one observation buffer, overwritten by every step (no allocation)."""
    _check_model(data, model)
    return _cls("VecEnv", data.geometry)(data, batch, split, glimpses, seed, model, reward,
                                         memorize, copy)


def _shape(geometry):
    return getattr(_core, f"shape_{geometry}")


def _observation_space(self):
    N, M, C, H, W = _shape(self.geometry)
    lead = (self.num_envs,) if hasattr(self, "num_envs") else ()
    return spaces.Dict({
        "view": spaces.Box(-1.0, 1.0, lead + (C, H, W), _np.float32),
        "proprioception": spaces.Box(-float(max(N, M)), float(max(N, M)), lead + (3,),
                                     _np.float32),
        "t": spaces.Box(0, self.glimpses - 1, lead, _np.int64) if lead else spaces.Discrete(
            self.glimpses),
    })


def _single_observation_space(self):
    N, M, C, H, W = _shape(self.geometry)
    return spaces.Dict({
        "view": spaces.Box(-1.0, 1.0, (C, H, W), _np.float32),
        "proprioception": spaces.Box(-float(max(N, M)), float(max(N, M)), (3,), _np.float32),
        "t": spaces.Discrete(self.glimpses),
    })


for _g in geometries:
    _env = getattr(_core, f"LookAroundEnv_{_g}")
    _env.action_space = property(lambda self: spaces.Discrete(len(action_motions)))
    _env.observation_space = property(_observation_space)
    _env.metadata = {"render_modes": []}
    _vec = getattr(_core, f"VecEnv_{_g}")
    _vec.single_action_space = property(lambda self: spaces.Discrete(len(action_motions)))
    _vec.action_space = property(
        lambda self: spaces.MultiDiscrete([len(action_motions)] * self.num_envs))
    _vec.single_observation_space = property(_single_observation_space)
    _vec.observation_space = property(_observation_space)
    _vec.metadata = {"autoreset_mode": "next_step"}
for _name in ("LookAroundEnv", "VecEnv"):
    for _g in geometries:
        _c = getattr(_core, f"{_name}_{_g}")
        _c.close = lambda self: None
del _g, _env, _vec, _name, _c


def run_experiment(name, args=()):
    """Runs the lookaround_<name> program's protocol in-process with its flags (e.g.
    ["--quick", "--out", folder]) and returns its results.json as a dict (with "run_folder"), or
    with --seeds / --budgets a list of them. The GIL is released; progress goes to stderr as in
    C++; Ctrl-C stops it at the next episode batch (KeyboardInterrupt)."""
    args = [_os.fspath(a) if isinstance(a, _os.PathLike) else str(a) for a in args]
    runs = []
    for folder, text in _core.run_experiment(name, args):
        # The file itself when it is there: it also carries the version and commit (run.json's).
        on_disk = _os.path.join(folder, "results.json")
        if _os.path.isfile(on_disk):
            with open(on_disk) as f:
                text = f.read()
        r = _json.loads(text)
        r["run_folder"] = folder
        runs.append(r)
    if not runs:
        return None  # --help
    return runs[0] if len(runs) == 1 else runs
