"""Data: the procedural generators, .lkd / .h5 files, and viewgrids as read-only numpy views
of the C++ buffers that keep their owner alive."""

import gc

import numpy as np
import pytest

import lookaround
from conftest import needs


def test_scenes_shape_dtype_and_splits(data):
    v = data.viewgrids("train")
    assert v.shape == (16, 4, 8, 3, 32, 32) and v.dtype == np.uint8
    assert data.viewgrids("val").shape[0] == 4 and data.viewgrids("test").shape[0] == 3
    assert data.geometry == "sun360"
    assert len(data.mean) == 3 and all(0 < m < 255 for m in data.mean)
    assert np.allclose(data.mean, v.reshape(16, 32, 3, -1).mean(axis=(0, 1, 3)))
    assert v.std() > 10  # not blank


@needs('sun360_16')
def test_scenes_follow_the_seed():
    a = lookaround.scenes(train=2, val=0, test=0, seed=9, geometry="sun360_16")
    b = lookaround.scenes(train=2, val=0, test=0, seed=9, geometry="sun360_16")
    c = lookaround.scenes(train=2, val=0, test=0, seed=10, geometry="sun360_16")
    assert np.array_equal(a.viewgrids(), b.viewgrids())
    assert not np.array_equal(a.viewgrids(), c.viewgrids())
    assert a.viewgrids().shape == (2, 4, 8, 3, 16, 16)


def test_viewgrids_are_read_only_views_without_copies(data):
    a, b = data.viewgrids("train"), data.viewgrids("train")
    assert np.shares_memory(a, b)
    assert not a.flags.writeable and not a.flags.owndata
    with pytest.raises(ValueError):
        a[0, 0, 0, 0, 0, 0] = 1


@needs('sun360_16')
def test_a_view_keeps_its_dataset_alive():
    d = lookaround.scenes(train=2, val=0, test=0, seed=4, geometry="sun360_16")
    v = d.viewgrids()
    copy = v.copy()
    del d
    gc.collect()
    lookaround.scenes(train=4, val=0, test=0, seed=5, geometry="sun360_16")  # reuse freed memory
    assert np.array_equal(v, copy)


@needs('modelnet_16')
def test_objects_and_their_labels():
    d = lookaround.objects(train=3, val=0, test=2, seed=2, geometry="modelnet_16")
    assert d.viewgrids().shape == (3, 6, 10, 1, 16, 16)
    labels = d.labels("train")
    assert set(labels) >= {"category", "light", "surface_area"}
    assert labels["category"].shape == (3,) and not labels["category"].flags.writeable
    assert list(labels["category"]) == [0, 1, 2]  # categories in turn
    assert len(d.category_names) >= 3
    with pytest.raises(ValueError, match="grayscale"):
        lookaround.objects(geometry="sun360")


@needs('sun360_16')
def test_native_file_round_trip_and_geometry_detection(tmp_path):
    d = lookaround.scenes(train=3, val=1, test=2, seed=6, geometry="sun360_16")
    path = tmp_path / "d.lkd"
    d.save(str(path))
    e = lookaround.load(path)  # no geometry given: the one the file fits
    assert e.geometry == "sun360_16"
    for split in ("train", "val", "test"):
        assert np.array_equal(d.viewgrids(split), e.viewgrids(split))


@needs('sun360_16')
def test_hdf5_round_trip(tmp_path):
    d = lookaround.scenes(train=2, val=0, test=1, seed=6, geometry="sun360_16")
    path = tmp_path / "d.h5"
    try:
        d.save(str(path))
    except RuntimeError as e:
        pytest.skip(str(e))  # a build without LOOKAROUND_WITH_HDF5
    e = lookaround.load(path, geometry="sun360_16")
    assert np.array_equal(d.viewgrids("test"), e.viewgrids("test"))


@needs('sun360_16')
def test_from_arrays_copies_and_checks():
    raw = np.random.default_rng(0).integers(0, 256, (2, 4, 8, 3, 16, 16), dtype=np.uint8)
    d = lookaround.from_arrays(raw, test=raw[:1], geometry="sun360_16")
    assert np.array_equal(d.viewgrids(), raw) and not np.shares_memory(d.viewgrids(), raw)
    assert d.size("test") == 1 and d.size("val") == 0
    with pytest.raises(ValueError, match="dtype float32, expected uint8"):
        lookaround.from_arrays(raw.astype(np.float32), geometry="sun360_16")
    with pytest.raises(ValueError, match=r"shape \(2, 4, 8, 3, 16, 8\)"):
        lookaround.from_arrays(raw[..., :8], geometry="sun360_16")
