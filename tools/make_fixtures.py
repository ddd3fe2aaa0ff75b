#!/usr/bin/python3
"""Regenerates the PyTorch reference fixtures under tests/fixtures/nn/ (and others).

Needs Debian's python3-torch (PyTorch 1.13); the tests themselves never need PyTorch.
Each module in tools/fixtures/ with a generate(out_dir) function contributes its files:
    /usr/bin/python3 tools/make_fixtures.py            # all of them
    /usr/bin/python3 tools/make_fixtures.py linear     # just tools/fixtures/linear.py
"""
import importlib
import pathlib
import sys

import torch

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))


def main(argv):
    torch.manual_seed(0)
    torch.set_num_threads(1)
    names = argv[1:] or sorted(p.stem for p in (HERE / "fixtures").glob("*.py")
                               if p.stem not in ("__init__", "fixture_io"))
    out = ROOT / "tests" / "fixtures" / "nn"
    out.mkdir(parents=True, exist_ok=True)
    for name in names:
        module = importlib.import_module("fixtures." + name)
        if not hasattr(module, "generate"):
            continue
        written = module.generate(out)
        for path in written or []:
            print("wrote", pathlib.Path(path).relative_to(ROOT))


if __name__ == "__main__":
    main(sys.argv)
