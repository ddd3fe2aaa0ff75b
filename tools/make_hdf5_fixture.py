#!/usr/bin/python3
"""Writes the HDF5 fixtures of tests/adapters/ with h5py (Debian: python3-h5py), the way the
published SUN360 / ModelNet files are laid out: datasets train, val, test of uint8
(count, N, M, C, H, W), here for a small geometry with sun360's angles: N=4, M=8, C=3, 8x8 views.

    /usr/bin/python3 tools/make_hdf5_fixture.py [OUTPUT_DIR]   (default tests/fixtures/hdf5)
(Debian's python3, which has python3-h5py; a pyenv python may not.)

Pixel values follow a formula that the C++ test recomputes by hand:
    value(split s, item i, n, m, c, h, w) = (31*s + 7*i + 3*n + 5*m + 11*c + 13*h + 17*w) % 256
with s = 0, 1, 2 for train, val, test. Labels: <split>_category = (i % 3) as int64 (the loader
converts any numeric type to float), <split>_surface_area = i / 10 as float64 in train only.
category_names are variable-length UTF-8 strings (h5py's default for str).

Also writes files that the loader must refuse: bad_rank.h5 (train of rank 5), bad_dtype.h5
(train as float32), bad_geometry.h5 (train with 16x16 views), bad_labels.h5 (train_category
one value short) and only_test.h5 (only a test split, like the unseen-class files).
"""
import os
import sys

import h5py
import numpy as np

N, M, C, H, W = 4, 8, 3, 8, 8
COUNTS = {"train": 3, "val": 2, "test": 2}


def grids(split_index, count, h=H, w=W):
    i, n, m, c, y, x = np.ogrid[:count, :N, :M, :C, :h, :w]
    v = 31 * split_index + 7 * i + 3 * n + 5 * m + 11 * c + 13 * y + 17 * x
    return (v % 256).astype(np.uint8)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("tests", "fixtures", "hdf5")
    os.makedirs(out, exist_ok=True)
    opts = dict(track_order=False)

    with h5py.File(os.path.join(out, "tiny_sun360_8.h5"), "w", **opts) as f:
        for s, (name, count) in enumerate(COUNTS.items()):
            f.create_dataset(name, data=grids(s, count), compression="gzip")
            f.create_dataset(name + "_category", data=np.arange(count, dtype=np.int64) % 3)
        f.create_dataset("train_surface_area", data=np.arange(3, dtype=np.float64) / 10)
        f.create_dataset("category_names", data=["beach", "forest", "café"],
                         dtype=h5py.string_dtype("utf-8"))

    with h5py.File(os.path.join(out, "only_test.h5"), "w") as f:
        f.create_dataset("test", data=grids(2, 2))

    with h5py.File(os.path.join(out, "bad_rank.h5"), "w") as f:
        f.create_dataset("train", data=grids(0, 3).reshape(3, N * M, C, H, W))

    with h5py.File(os.path.join(out, "bad_dtype.h5"), "w") as f:
        f.create_dataset("train", data=grids(0, 3).astype(np.float32))

    with h5py.File(os.path.join(out, "bad_geometry.h5"), "w") as f:
        f.create_dataset("train", data=grids(0, 1, 16, 16))

    with h5py.File(os.path.join(out, "bad_labels.h5"), "w") as f:
        f.create_dataset("train", data=grids(0, 3))
        f.create_dataset("train_category", data=np.zeros(2, dtype=np.int32))


if __name__ == "__main__":
    main()
