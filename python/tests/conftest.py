"""Fixtures of the Python module's tests: a tiny dataset file, a freshly initialised checkpoint
(made by the C++ reference program) and, for the protocol tests, a quick run of the sun360
experiment on that dataset."""

import json
import os
import subprocess

import numpy as np
import pytest

import lookaround

REFERENCE = os.environ.get("LOOKAROUND_REFERENCE", "")


def reference(*args):
    """Runs the C++ reference program (python/tests/reference_episode.cpp); its JSON output."""
    if not os.path.exists(REFERENCE):
        pytest.skip("LOOKAROUND_REFERENCE (the C++ reference program) is not built")
    # A sanitized build links the sanitizers into the program: no preloaded runtime for it.
    env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
    out = subprocess.run([REFERENCE, *map(str, args)], check=True, capture_output=True, text=True,
                         env=env)
    return json.loads(out.stdout) if out.stdout.strip() else None


@pytest.fixture(scope="session")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("lookaround")


@pytest.fixture(scope="session")
def data():
    return lookaround.scenes(train=16, val=4, test=3, seed=3)


@pytest.fixture(scope="session")
def data_file(data, workdir):
    path = workdir / "tiny.lkd"
    data.save(str(path))
    return path


@pytest.fixture(scope="session")
def checkpoint(data_file, workdir):
    """A freshly initialised sun360 model (pole prior 2, recorded in its metadata)."""
    path = workdir / "init.ckpt"
    reference("init", data_file, path, 2, 5)
    return path


@pytest.fixture(scope="session")
def model(checkpoint):
    return lookaround.Model.load(checkpoint)


def rng_actions(seed, n):
    return [int(a) for a in np.random.default_rng(seed).integers(0, 25, n)]


def needs(*geometries):
    """Skips a test when the module was built without these geometries
    (LOOKAROUND_PYTHON_GEOMETRIES: the sanitizer build compiles sun360 alone)."""
    missing = [g for g in geometries if g not in lookaround.geometries]
    return pytest.mark.skipif(bool(missing), reason=f"built without {', '.join(missing)}")
