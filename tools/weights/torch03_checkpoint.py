"""Writes a checkpoint as the published code's train.py saves one under torch 0.3.1 and Python 2.7
(srama2512/visual-exploration, srama2512/sidekicks pin both), byte for byte in form, without
either: numpy only.

What such a file has that a torch 1.13 state dict does not (DESIGN.md §13):
- the legacy serialization (torch < 1.6): pickles of the magic number, protocol 1001 and the
  system info, then the object, then the sorted storage keys, then each storage as an int64
  element count and its raw little-endian bytes;
- Python 2 pickles (protocol 2): strings are byte strings (SHORT_BINSTRING), an int over 32 bits
  is a text INT, an OrderedDict reduces to a list of [key, value] lists, argparse.Namespace goes
  through NEWOBJ + BUILD;
- tensors rebuilt by torch._utils._rebuild_tensor (no requires_grad, no hooks: 0.4's _v2);
- storages of torch.cuda.FloatStorage at 'cuda:0' (opts.iscuda defaults to True), the LSTM's four
  tensors views into one cuDNN weight buffer (flatten_parameters), at offsets;
- no BatchNorm num_batches_tracked (torch 0.4.1), no _metadata (versions) on the state dict;
- no critic.* when opts.baselineType is 'average', the default of both repositories;
- the dict train.py saves: epoch, state_dict, optimizer, opts, best_val_error, train_history,
  val_history.

    write(path, state_dict, opts, optimizer_params=...)   # state_dict: name -> numpy float32
"""
import struct

import numpy as np

MAGIC_NUMBER = 0x1950A86A20F9469CFC6C
PROTOCOL_VERSION = 1001


class Global:
    def __init__(self, module, name):
        self.module, self.name = module, name


class Namespace:
    """argparse.Namespace as Python 2 pickles it."""
    def __init__(self, **fields):
        self.fields = fields


class Tensor:
    """A view of `storage` (a Storage) as torch 0.3's FloatTensor.__reduce__ pickles it."""
    def __init__(self, storage, offset, shape):
        self.storage, self.offset, self.shape = storage, offset, tuple(shape)
        stride, s = [], 1
        for d in reversed(self.shape):
            stride.insert(0, s)
            s *= d
        self.stride = tuple(stride)


class Storage:
    def __init__(self, data, key, location="cuda:0"):
        self.data = np.ascontiguousarray(data, dtype="<f4").reshape(-1)
        self.key, self.location = key, location


class OrderedDict:
    def __init__(self, items):
        self.items = list(items)


class _Py2Pickler:
    """The opcodes Python 2.7's cPickle writes at protocol 2 for the objects above."""
    def __init__(self):
        self.out = bytearray()
        self.memo = {}

    def put(self, key):
        n = len(self.memo)
        self.memo[key] = n
        self.out += b"q" + bytes([n]) if n < 256 else b"r" + struct.pack("<I", n)

    def get(self, key):
        n = self.memo[key]
        self.out += b"h" + bytes([n]) if n < 256 else b"j" + struct.pack("<I", n)

    def save(self, obj):
        o = self.out
        if obj is None:
            o += b"N"
        elif obj is True or obj is False:
            o += b"\x88" if obj else b"\x89"
        elif isinstance(obj, int):
            if 0 <= obj < 256:
                o += b"K" + bytes([obj])
            elif 0 <= obj < 65536:
                o += b"M" + struct.pack("<H", obj)
            elif -2 ** 31 <= obj < 2 ** 31:
                o += b"J" + struct.pack("<i", obj)
            elif -2 ** 63 <= obj < 2 ** 63:  # a Python 2 int over 32 bits: text
                o += b"I" + str(obj).encode() + b"\n"
            else:  # a Python 2 long
                n = (obj.bit_length() + 8) // 8
                o += b"\x8a" + bytes([n]) + obj.to_bytes(n, "little", signed=True)
        elif isinstance(obj, float):
            o += b"G" + struct.pack(">d", obj)
        elif isinstance(obj, str):  # a Python 2 byte string
            if ("s", obj) in self.memo:
                return self.get(("s", obj))
            b = obj.encode("ascii")
            o += (b"U" + bytes([len(b)]) if len(b) < 256 else b"T" + struct.pack("<I", len(b))) + b
            self.put(("s", obj))
        elif isinstance(obj, Global):
            key = ("g", obj.module, obj.name)
            if key in self.memo:
                return self.get(key)
            o += b"c" + obj.module.encode() + b"\n" + obj.name.encode() + b"\n"
            self.put(key)
        elif isinstance(obj, tuple):
            if not obj:
                o += b")"
                return
            if len(obj) > 3:
                o += b"("
            for x in obj:
                self.save(x)
            o += {1: b"\x85", 2: b"\x86", 3: b"\x87"}.get(len(obj), b"t")
            self.put(("id", id(obj)))
        elif isinstance(obj, list):
            o += b"]"
            self.put(("id", id(obj)))
            self._batch(obj, b"a", b"e")
        elif isinstance(obj, dict):
            o += b"}"
            self.put(("id", id(obj)))
            self._batch(list(obj.items()), b"s", b"u", pairs=True)
        elif isinstance(obj, OrderedDict):
            self.save(Global("collections", "OrderedDict"))
            self.save(([[k, v] for k, v in obj.items],))
            o += b"R"
            self.put(("id", id(obj)))
        elif isinstance(obj, Namespace):
            self.save(Global("argparse", "Namespace"))
            o += b")\x81"  # EMPTY_TUPLE NEWOBJ
            self.put(("id", id(obj)))
            self.save(obj.fields)
            o += b"b"  # BUILD
        elif isinstance(obj, Tensor):
            self.save(Global("torch._utils", "_rebuild_tensor"))
            o += b"("
            s = obj.storage
            self.save(("storage", Global("torch.cuda" if s.location.startswith("cuda") else "torch",
                                         "FloatStorage"), s.key, s.location, s.data.size, None))
            o += b"Q"  # BINPERSID
            self.save(obj.offset)
            self.save(obj.shape)
            self.save(obj.stride)
            o += b"t"
            self.put(("id", id(obj)))
            o += b"R"
            self.put(("id", id(obj), "r"))
        else:
            raise TypeError(type(obj))

    def _batch(self, items, one, many, pairs=False):
        for at in range(0, len(items), 1000):  # Python 2 batches 1000 at a time
            chunk = items[at:at + 1000]
            if len(chunk) > 1:
                self.out += b"("
            for x in chunk:
                if pairs:
                    self.save(x[0])
                    self.save(x[1])
                else:
                    self.save(x)
            self.out += many if len(chunk) > 1 else one

    def dump(self, obj):
        self.out += b"\x80\x02"
        self.save(obj)
        self.out += b"."
        return bytes(self.out)


def _pickle(obj):
    return _Py2Pickler().dump(obj)


def write(path, state_dict, opts, lstm="aggregate", adam_params=("sense_pro.0.weight",),
          location="cuda:0", epoch=41):
    """state_dict: ordered name -> numpy array (float32 values), without counters. opts: dict of
    the published options. The optimizer's state holds Adam's moments for `adam_params` only (a
    real file holds them for every parameter; the converter drops them whatever they hold)."""
    storages, tensors, keys = [], {}, iter(range(94000000000000, 95000000000000, 3184))
    # The LSTM's tensors: views into one flat buffer, as cuDNN's flatten_parameters leaves them.
    flat = [n for n in state_dict if n.startswith(lstm + ".")]
    if flat:
        buf = np.concatenate([np.asarray(state_dict[n], "<f4").reshape(-1) for n in flat])
        s = Storage(buf, str(next(keys)), location)
        storages.append(s)
        at = 0
        for n in flat:
            tensors[n] = Tensor(s, at, state_dict[n].shape)
            at += int(np.prod(state_dict[n].shape))
    for n, v in state_dict.items():
        if n not in tensors:
            s = Storage(np.asarray(v, "<f4"), str(next(keys)), location)
            storages.append(s)
            tensors[n] = Tensor(s, 0, np.shape(v))
    ids = {n: 139872413200000 + 72 * k for k, n in enumerate(state_dict)}  # id() of each Parameter
    adam = {}
    for n in adam_params:
        moments = []
        for scale in (1e-3, 1e-6):
            s = Storage(np.full(np.shape(state_dict[n]), scale, "<f4"), str(next(keys)), location)
            storages.append(s)
            moments.append(Tensor(s, 0, np.shape(state_dict[n])))
        adam[ids[n]] = {"step": 12000, "exp_avg": moments[0], "exp_avg_sq": moments[1]}
    optimizer = {"state": adam, "param_groups": [{
        "lr": float(opts.get("lr", 1e-4)), "betas": (0.9, 0.999), "eps": 1e-08,
        "weight_decay": float(opts.get("weight_decay", 1e-6)), "params": list(ids.values())}]}
    history = [[e, 0.05 - 1e-4 * e] for e in range(epoch + 1)]
    checkpoint = {"epoch": epoch, "state_dict": OrderedDict(tensors.items()),
                  "optimizer": optimizer, "opts": Namespace(**opts),
                  "best_val_error": 0.0301, "train_history": history, "val_history": history}
    sys_info = {"protocol_version": PROTOCOL_VERSION, "little_endian": True,
                "type_sizes": {"short": 2, "int": 4, "long": 8}}
    keys_sorted = sorted(s.key for s in storages)
    by_key = {s.key: s for s in storages}
    with open(path, "wb") as f:
        for head in (MAGIC_NUMBER, PROTOCOL_VERSION, sys_info):
            f.write(_pickle(head))
        f.write(_pickle(checkpoint))
        f.write(_pickle(keys_sorted))
        for k in keys_sorted:
            f.write(struct.pack("<q", by_key[k].data.size))
            f.write(by_key[k].data.tobytes())


def published_opts(N, M, C, A, mean, std, baseline="average"):
    """The options train.py pickles (visual-exploration src/look-around/arguments.py defaults)."""
    act_to_delta, delta_to_act, k = {}, {}, 0
    for i in range(-(A // 5 // 2), A // 5 // 2 + 1):
        for j in range(-2, 3):
            act_to_delta[k], delta_to_act[(i, j)] = (i, j), k
            k += 1
    return {"h5_path": "data/SUN360/lookaround.h5", "epochs": 1000, "lr": 1e-4,
            "weight_decay": 1e-6, "init": "xavier", "shuffle": True, "seed": 123,
            "batch_size": 32, "lambda_entropy": 1e-4, "critic_coeff": 1e-2, "fix_decode": False,
            "training_setting": 1, "dataset": 0, "iscuda": True, "actOnElev": True,
            "actOnAzim": False, "actOnTime": True, "knownElev": True, "knownAzim": False,
            "load_model": "", "greedy": False, "save_path": "models/lookaround",
            "memorize_views": False, "mean_subtract": True, "actorType": "actor", "const_act": 0,
            "baselineType": baseline, "act_full_obs": False, "critic_full_obs": False,
            "expert_trajectories": False, "T": 4, "M": M, "N": N, "delta_M": 5, "delta_N": A // 5,
            "wrap_azimuth": True, "wrap_elevation": False, "reward_scale": 1,
            "expert_rewards": False, "start_view": 0, "A": A, "num_channels": C,
            "mean": list(mean), "std": list(std), "act_to_delta": act_to_delta,
            "delta_to_act": delta_to_act}
