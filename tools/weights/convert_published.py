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
        try:
            obj = torch.load(path, map_location="cpu")
        except UnicodeDecodeError:
            # A Python 2 pickle (the published code runs on 2.7) holding raw byte strings, as
            # numpy scalars and arrays pickle: latin1 is the encoding that keeps their bytes.
            obj = torch.load(path, map_location="cpu", encoding="latin1")
    except (pickle.UnpicklingError, EOFError, RuntimeError, ValueError) as e:
        raise SystemExit("%s: not a PyTorch checkpoint (%s: %s)" % (path, type(e).__name__, e))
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


def fold_visual_exploration(sd):
    """A state dict of srama2512/visual-exploration's network (published_network.py,
    VisualExplorationNetwork) -> lookaround's layout, exact in evaluation up to float rounding:
    each BatchNorm before a ReLU folds into the Linear before it (W' = s W, b' = s (b - mean) +
    beta, s = gamma / sqrt(var + 1e-5)); the heads' BatchNorm after the second ReLU, which
    lookaround's layout has and this one lacks, becomes the identity (var + 1e-5 = 1 in float32).
    Fine-tuning the result trains sidekicks' network, not this one. None for any other layout."""
    if not ("fuse.1.running_mean" in sd and "fuse.4.running_mean" in sd and "fuse.3.weight" in sd):
        return None
    out, counters = {}, any(k.endswith("num_batches_tracked") for k in sd)

    def fold(lin, bn, dst):
        g, beta = sd[bn + ".weight"].double(), sd[bn + ".bias"].double()
        s = g / torch.sqrt(sd[bn + ".running_var"].double() + 1e-5)
        out[dst + ".weight"] = (sd[lin + ".weight"].double() * s[:, None]).float()
        out[dst + ".bias"] = ((sd[lin + ".bias"].double() - sd[bn + ".running_mean"].double()) * s
                              + beta).float()

    def copy(src, dst, fields=("weight", "bias")):
        for f in fields + (("num_batches_tracked",) if "running_mean" in fields and counters
                           else ()):
            out[dst + "." + f] = sd[src + "." + f]
    bn_fields = ("weight", "bias", "running_mean", "running_var")
    for k, v in sd.items():
        if not k.startswith(("fuse.", "act.", "critic.")):
            out[k] = v
    fold("fuse.0", "fuse.1", "fuse.0")
    copy("fuse.3", "fuse.2")
    copy("fuse.4", "fuse.3", bn_fields)
    for head in ("act", "critic"):
        if head + ".0.weight" not in sd:
            continue
        fold(head + ".0", head + ".1", head + ".0")
        fold(head + ".3", head + ".4", head + ".2")
        out[head + ".4.weight"] = torch.ones(128)
        out[head + ".4.bias"] = torch.zeros(128)
        out[head + ".4.running_mean"] = torch.zeros(128)
        out[head + ".4.running_var"] = torch.full((128,), 1.0 - 1e-5)
        if counters:
            out[head + ".4.num_batches_tracked"] = torch.tensor(0)
        copy(head + ".6", head + ".5")
    return {k: out[k] for k in sorted(out, key=_published_order)}


def _published_order(name):
    parts = name.split(".")
    modules = ["sense_im", "sense_pro", "fuse", "aggregate", "lstm", "act", "critic", "decode"]
    index = int(parts[1]) if len(parts) > 2 and parts[1].isdigit() else 0
    return (modules.index(parts[0]) if parts[0] in modules else len(modules), index, name)


def option(opts, key):
    if opts is None:
        return None
    return opts.get(key) if isinstance(opts, dict) else getattr(opts, key, None)


def convert(src, dst, mean=None, narrow=False):
    sd, opts, stripped = load_published(src)
    meta = {"source": os.path.basename(src), "normalize_decoder_input": "true"}
    folded = fold_visual_exploration(sd)
    if folded is not None:
        sd = folded
        meta["published.layout"] = "visual-exploration, BatchNorms before ReLU folded"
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
    notes = ["stripped " + ", ".join(stripped)] if stripped else []
    if folded is not None:
        notes.append("visual-exploration's network: its BatchNorms before ReLU folded into the "
                     "Linears (the same function in evaluation)")
    bns = [k[:-len(".running_mean")] for k in sd if k.endswith(".running_mean")]
    if bns and not any(k.endswith(".num_batches_tracked") for k in sd):
        notes.append("no BatchNorm step counters (torch < 0.4.1): lookaround counts from 0")
    if not any(k.startswith("critic.") for k in sd):
        notes.append("no critic (baselineType 'average')")
    dtypes = {k: narrowest(t) for k, t in sd.items() if t.is_floating_point()} if narrow else None
    safetensors_io.write(dst, sd, meta, dtypes)
    print("%s -> %s: %d tensors%s" % (src, dst, len(sd), "; " + "; ".join(notes) if notes else ""))
    return sd


def narrowest(t):
    """The narrowest of BF16, F16, F32 that holds every value of t exactly."""
    for name, dtype in (("BF16", torch.bfloat16), ("F16", torch.float16)):
        if torch.equal(t.to(dtype).float(), t.float()):
            return name
    return "F32"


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
    selftest_torch03(net)
    selftest_visual_exploration()


def selftest_torch03(net):
    """The published code's own checkpoints: torch 0.3.1 under Python 2.7 (torch03_checkpoint)."""
    import pickletools
    from weights import torch03_checkpoint as t03
    sd = {k: v.numpy() for k, v in net.state_dict().items()
          if not k.endswith("num_batches_tracked") and not k.startswith("critic.")}
    opts = t03.published_opts(4, 8, 3, 25, [119.16, 107.68, 95.12], [61.88, 61.72, 67.24])
    fixture = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests",
                           "fixtures", "weights", "published_small_torch03.net")
    with tempfile.TemporaryDirectory() as d:
        src = os.path.join(d, "model_best.net")
        t03.write(src, sd, opts)
        # The file is what 0.3.1 writes: Python 2 byte strings, _rebuild_tensor, CUDA storages.
        with open(src, "rb") as f:
            for _ in range(3):
                pickle.load(f)
            ops = {op.name for op, arg, _ in pickletools.genops(f)}
            f.seek(0)
            head = f.read(1 << 16)
        assert {"SHORT_BINSTRING", "BINPERSID", "NEWOBJ", "GLOBAL"} <= ops, ops
        assert "BINUNICODE" not in ops and b"_rebuild_tensor\n" in head, "not a Python 2 pickle"
        assert b"torch.cuda\nFloatStorage" in head and b"cuda:0" in head
        dst = src + ".safetensors"
        convert(src, dst)
        back, meta = safetensors_io.read(dst)
        assert set(back) == set(sd), sorted(set(back) ^ set(sd))
        for k in sd:  # the LSTM's views into one buffer come back as their own tensors
            assert torch.equal(back[k], torch.from_numpy(sd[k])), k
        assert not any(k.endswith("num_batches_tracked") or k.startswith("critic.") for k in back)
        assert meta["mean"] == "119.16,107.68,95.12" and meta["published.baselineType"] == "average"
        # PyTorch 1.13 itself takes the converted state dict, counting the BatchNorms from 0.
        net2 = type(net)(4, 8, 3, 25, 32)
        missing, unexpected = net2.load_state_dict(back, strict=False)
        assert not unexpected and all(k.startswith("critic.") for k in missing), missing
        assert int(net2.fuse[3].num_batches_tracked) == 0
        # A damaged file is named, not a traceback.
        bad = os.path.join(d, "damaged.net")
        with open(src, "rb") as f, open(bad, "wb") as g:
            g.write(f.read()[:5000])
        try:
            convert(bad, bad + ".safetensors")
            raise AssertionError("a truncated checkpoint converted")
        except SystemExit as e:
            assert "not a PyTorch checkpoint" in str(e), e
    if os.path.exists(fixture):  # the committed one holds published_small.safetensors' weights
        with tempfile.TemporaryDirectory() as d:
            convert(fixture, os.path.join(d, "f.safetensors"))
            got, _ = safetensors_io.read(os.path.join(d, "f.safetensors"))
            want, _ = safetensors_io.read(os.path.join(os.path.dirname(fixture),
                                                      "published_small.safetensors"))
            for k, v in want.items():
                if k.endswith("num_batches_tracked") or k.startswith("critic."):
                    assert k not in got, k
                else:
                    assert torch.equal(got[k], v), k
    print("selftest: torch 0.3.1 / Python 2.7 checkpoints (legacy pickles, CUDA storages, a flat "
          "LSTM buffer, no step counters, no critic) converted, values equal")


def selftest_visual_exploration():
    """visual-exploration's network (BatchNorms before the ReLUs), saved as its train.py does
    under torch 0.3.1, converts to lookaround's layout with the same outputs in evaluation."""
    from weights import torch03_checkpoint as t03
    from weights.published_network import (PublishedNetwork, VisualExplorationNetwork,
                                           episode_inputs, run_episode)
    gen = torch.Generator().manual_seed(5)
    ve = VisualExplorationNetwork(4, 8, 3, 25, 32)
    sd = ve.state_dict()
    bns = {k[:-len(".running_mean")] for k in sd if k.endswith(".running_mean")}
    with torch.no_grad():
        for k, t in sd.items():
            layer, field = k.rsplit(".", 1)
            if field == "running_var":
                t.copy_(0.5 + torch.rand(t.shape, generator=gen))
            elif layer in bns and field != "num_batches_tracked":
                t.copy_((1.0 if field == "weight" else 0.0) + 0.2 * torch.randn(t.shape, generator=gen))
    old = {k: v.numpy() for k, v in sd.items() if not k.endswith("num_batches_tracked")}
    with tempfile.TemporaryDirectory() as d:
        src = os.path.join(d, "model_best.net")
        t03.write(src, old, t03.published_opts(4, 8, 3, 25, [119.16, 107.68, 95.12],
                                               [61.88, 61.72, 67.24], baseline="critic"))
        convert(src, src + ".safetensors")
        back, meta = safetensors_io.read(src + ".safetensors")
    assert meta["published.layout"].startswith("visual-exploration"), meta
    net = PublishedNetwork(4, 8, 3, 25, 32)
    missing, unexpected = net.load_state_dict(back, strict=False)
    assert not unexpected and all(k.endswith("num_batches_tracked") for k in missing), missing
    worst = 0.0
    inputs = episode_inputs(2, 3, 32, 4)
    for want, got in zip(run_episode(ve, inputs), run_episode(net, inputs)):
        for a, b in zip(want, got):
            worst = max(worst, ((a - b).abs().max() / a.abs().max()).item())
    assert worst < 1e-5, worst
    print("selftest: visual-exploration's network (BatchNorms before ReLU) folded into "
          "lookaround's layout: worst relative difference over an episode %.2g" % worst)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("src", nargs="?")
    p.add_argument("dst", nargs="?")
    p.add_argument("--mean", help="channel means, comma-separated (0-255 scale)")
    p.add_argument("--narrow", action="store_true",
                   help="store each tensor in the narrowest of BF16, F16, F32 holding it exactly")
    p.add_argument("--selftest", action="store_true")
    a = p.parse_args()
    if a.selftest:
        selftest()
    elif a.src and a.dst:
        convert(a.src, a.dst, [float(x) for x in a.mean.split(",")] if a.mean else None, a.narrow)
    else:
        p.error("give IN and OUT, or --selftest")
