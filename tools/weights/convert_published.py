#!/usr/bin/python3
"""Converts a checkpoint of the published code (srama2512/visual-exploration, srama2512/sidekicks:
`model_best.net`, `model_latest.net`, any `.pth`) to a safetensors file lookaround reads.

    /usr/bin/python3 tools/weights/convert_published.py IN.net OUT.safetensors [--mean 119.16,107.68,95.12]
    /usr/bin/python3 tools/weights/convert_published.py --selftest

The file may be a torch.save dict holding the state_dict under 'state_dict' (the published
train.py), 'policy_state_dict', 'model' or 'net', a bare state_dict, or a pickled nn.Module; in the
zip format of torch >= 1.6 or the legacy pickle sequence of torch 0.3 - 1.5. Classes of the
published code that are not importable here (its opts, its modules) load as stand-ins. Known
wrappers are stripped from the names ('module.' of DataParallel, 'policy.', '_orig_mod.'); the
optimizer state is dropped. Metadata: the channel mean (from opts, --mean or the published
defaults by channel count), normalize_decoder_input (the published decoder reads the
L1-normalised h) and the published options that change the network."""
import argparse
import os
import pickle
import sys
import tempfile
import types

import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from weights import safetensors_io  # noqa: E402

WRAPPERS = ("module.", "policy.", "_orig_mod.")
# The published code's means (create_spl_demo_scores.py): SUN360 (3 channels), ModelNet (1).
PUBLISHED_MEANS = {3: [119.16, 107.68, 95.12], 1: [193.0162338615919]}
OPTIONS = ("T", "M", "N", "A", "delta_M", "delta_N", "knownElev", "knownAzim", "actOnElev",
           "actOnAzim", "actOnTime", "baselineType", "mean_subtract", "act_full_obs",
           "critic_full_obs", "init", "dataset")


class _StandIn:
    """Any class of the published code: keeps the pickled state as attributes."""
    def __init__(self, *a, **k):
        pass

    def __setstate__(self, state):
        if isinstance(state, dict):
            self.__dict__.update(state)


class _Unpickler(pickle.Unpickler):
    def find_class(self, module, name):
        try:
            return super().find_class(module, name)
        except (ImportError, AttributeError):
            return type(name, (_StandIn,), {"__module__": module})


def load_published(path):
    # torch 1.13 (Debian's) ignores torch.load's pickle_module argument and always subclasses
    # pickle.Unpickler: swap ours in for the duration of the load.
    original = pickle.Unpickler
    pickle.Unpickler = _Unpickler
    try:
        obj = torch.load(path, map_location="cpu")
    finally:
        pickle.Unpickler = original
    opts = None
    if isinstance(obj, dict):
        opts = obj.get("opts")
        for key in ("state_dict", "policy_state_dict", "model", "net"):
            if key in obj and isinstance(obj[key], dict):
                obj = obj[key]
                break
    if isinstance(obj, torch.nn.Module):
        obj = obj.state_dict()
    if not isinstance(obj, dict) or not all(torch.is_tensor(v) for v in obj.values()):
        raise SystemExit("%s: no state_dict found (keys: %s)" % (path, list(obj)[:10] if isinstance(obj, dict) else type(obj)))
    sd, stripped = {}, set()
    for name, t in obj.items():
        changed = True
        while changed:
            changed = False
            for w in WRAPPERS:
                if name.startswith(w):
                    name, changed = name[len(w):], True
                    stripped.add(w)
        sd[name] = t.detach().float() if t.is_floating_point() else t.detach().long()
    return sd, opts, sorted(stripped)


def option(opts, key):
    if opts is None:
        return None
    return opts.get(key) if isinstance(opts, dict) else getattr(opts, key, None)


def convert(src, dst, mean=None):
    sd, opts, stripped = load_published(src)
    meta = {"source": os.path.basename(src), "normalize_decoder_input": "true"}
    for key in OPTIONS:
        v = option(opts, key)
        if v is not None:
            meta["published." + key] = str(v)
    channels = sd["sense_im.0.weight"].shape[1] if "sense_im.0.weight" in sd else None
    m = mean or option(opts, "mean") or PUBLISHED_MEANS.get(channels)
    if m is not None:
        meta["mean"] = ",".join(repr(float(x)) for x in m)
    if option(opts, "mean_subtract") is False:
        print("warning: mean_subtract was off: the published decoder ends in ReLU, lookaround's in "
              "LeakyReLU(0.8); predictions will differ")
    safetensors_io.write(dst, sd, meta)
    print("%s -> %s: %d tensors%s" % (src, dst, len(sd),
          "; stripped " + ", ".join(stripped) if stripped else ""))
    return sd


def selftest():
    """Saves a published-style checkpoint in both torch formats, wrapped, and converts them."""
    from weights.published_network import PublishedNetwork
    net = PublishedNetwork(4, 8, 3, 25, 32)
    # A class of the published code that will not be importable at load time.
    fake = types.ModuleType("published_code_utils")
    fake.Options = type("Options", (), {"__module__": "published_code_utils"})
    sys.modules["published_code_utils"] = fake
    extra = fake.Options()
    extra.iscuda = False
    state = {"epoch": 3, "state_dict": {"module." + k: v for k, v in net.state_dict().items()},
             "opts": argparse.Namespace(mean=[1.0, 2.0, 3.0], actOnTime=True, mean_subtract=True),
             "optimizer": {"state": {}}, "best_val_error": 0.1, "extra": extra}
    with tempfile.TemporaryDirectory() as d:
        for zipped in (True, False):
            src = os.path.join(d, "model_best_%s.net" % ("zip" if zipped else "legacy"))
            sys.modules["published_code_utils"] = fake
            torch.save(state, src, _use_new_zipfile_serialization=zipped)
            del sys.modules["published_code_utils"]
            dst = src + ".safetensors"
            convert(src, dst)
            back, meta = safetensors_io.read(dst)
            want = net.state_dict()
            assert set(back) == set(want), "names differ"
            for k in want:
                assert torch.equal(back[k].to(want[k].dtype), want[k]), k
            assert meta["mean"] == "1.0,2.0,3.0" and meta["published.actOnTime"] == "True", meta
    print("selftest: zip and legacy checkpoints converted, names stripped, values equal")


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("src", nargs="?")
    p.add_argument("dst", nargs="?")
    p.add_argument("--mean", help="channel means, comma-separated (0-255 scale)")
    p.add_argument("--selftest", action="store_true")
    a = p.parse_args()
    if a.selftest:
        selftest()
    elif a.src and a.dst:
        convert(a.src, a.dst, [float(x) for x in a.mean.split(",")] if a.mean else None)
    else:
        p.error("give IN and OUT, or --selftest")
