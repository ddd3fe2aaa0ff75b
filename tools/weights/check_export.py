#!/usr/bin/python3
"""Checks a model exported by lookaround in PyTorch: load_state_dict(strict=True) into the
published network, run the recorded episode, compare with lookaround's outputs.

    /usr/bin/python3 tools/weights/check_export.py BUILD/tests/adapters/exported_small.safetensors \
        BUILD/tests/adapters/exported_small_outputs.safetensors tests/fixtures/weights/published_small_episode.lkfx

The first two files are written by the CTest "weights: a lookaround model and its outputs,
exported for the PyTorch check"; the episode's inputs come from the committed fixture."""
import pathlib
import struct
import sys

import numpy as np
import torch

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))
from weights import safetensors_io  # noqa: E402
from weights.published_network import from_state_dict_shapes, run_episode  # noqa: E402


def read_lkfx(path):
    out = {}
    with open(path, "rb") as f:
        assert f.read(4) == b"LKFX"
        _, count = struct.unpack("<II", f.read(8))
        for _ in range(count):
            (n,) = struct.unpack("<I", f.read(4))
            name = f.read(n).decode()
            (rank,) = struct.unpack("<I", f.read(4))
            shape = struct.unpack("<%dq" % rank, f.read(8 * rank))
            size = int(np.prod(shape)) if rank else 1
            out[name] = torch.from_numpy(np.frombuffer(f.read(4 * size), "<f4").copy().reshape(shape))
    return out


def main(model_path, outputs_path, episode_path):
    sd, meta = safetensors_io.read(model_path)
    net = from_state_dict_shapes(sd, normalize=meta.get("normalize_decoder_input", "true") == "true")
    net.load_state_dict(sd, strict=True)  # raises on any missing, unexpected or reshaped tensor
    want, _ = safetensors_io.read(outputs_path)
    ep = read_lkfx(episode_path)
    T = sum(1 for k in ep if k.startswith("im/"))
    C, H = net.C, net.H
    inputs = [(ep["im/%d" % t].reshape(-1, C, H, H), ep["pro/%d" % t]) for t in range(T)]
    worst = 0.0
    for t, (probs, value, pred) in enumerate(run_episode(net, inputs)):
        for name, got in (("probs", probs), ("value", value), ("pred", pred)):
            d = (got - want["%s/%d" % (name, t)]).abs().max().item()
            worst = max(worst, d)
            print("t=%d %-5s max |pytorch - lookaround| = %.3g" % (t, name, d))
    print("strict load: ok (%d tensors); worst difference %.3g (tolerance 1e-4)" % (len(sd), worst))
    return 0 if worst < 1e-4 else 1


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    sys.exit(main(*sys.argv[1:]))
