"""Minimal safetensors reader and writer (the format of DESIGN.md §11), so tools/ need only
PyTorch and numpy: Debian packages no python3-safetensors. read_arrays needs numpy alone and
names what is wrong with a damaged or foreign file (SafetensorsError)."""
import json
import struct

import numpy as np


class SafetensorsError(ValueError):
    pass

_DTYPES = {"F32": np.float32, "F64": np.float64, "F16": np.float16, "I64": np.int64,
           "I32": np.int32, "U8": np.uint8}


def _bf16_bytes(t):
    """float32 tensor -> bfloat16 bytes (round to nearest even, as torch does)."""
    import torch
    return t.detach().to(torch.bfloat16).view(torch.int16).numpy().astype("<i2").tobytes()


def write(path, tensors, metadata=None, dtypes=None):
    import torch  # noqa: F401  (tensors are torch tensors)

    """tensors: ordered dict name -> torch tensor. dtypes: optional name -> "F32" | "F16" |
    "BF16" | "I64" (default: F32 for floating tensors, I64 for integer ones)."""
    dtypes = dtypes or {}
    header, blobs, at = {}, [], 0
    if metadata:
        header["__metadata__"] = {k: str(v) for k, v in metadata.items()}
    for name, t in tensors.items():
        t = t.detach().cpu().contiguous()
        dtype = dtypes.get(name) or ("F32" if t.is_floating_point() else "I64")
        if dtype == "BF16":
            blob = _bf16_bytes(t.float())
        elif dtype == "F16":
            blob = t.float().numpy().astype("<f2").tobytes()
        elif dtype == "F32":
            blob = t.float().numpy().astype("<f4").tobytes()
        elif dtype == "I64":
            blob = t.long().numpy().astype("<i8").tobytes()
        else:
            raise ValueError("unsupported dtype " + dtype)
        header[name] = {"dtype": dtype, "shape": list(t.shape), "data_offsets": [at, at + len(blob)]}
        blobs.append(blob)
        at += len(blob)
    text = json.dumps(header, separators=(",", ":")).encode("utf-8")
    text += b" " * ((8 - len(text) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for blob in blobs:
            f.write(blob)


def read_arrays(path):
    """-> (dict name -> float32 / int64 numpy array, metadata dict); SafetensorsError names the
    problem of a file that is not well-formed safetensors."""
    def bad(what):
        raise SafetensorsError("%s: not a safetensors file: %s" % (path, what))
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 8:
        bad("%d bytes, shorter than the 8-byte header length" % len(data))
    (n,) = struct.unpack("<Q", data[:8])
    if n > len(data) - 8:
        bad("header length %d exceeds the file's %d bytes" % (n, len(data)))
    try:
        header = json.loads(data[8:8 + n])
    except (UnicodeDecodeError, ValueError) as e:
        bad("the header is not JSON (%s)" % e)
    if not isinstance(header, dict):
        bad("the header is not a JSON object")
    body = data[8 + n:]
    metadata = header.pop("__metadata__", {}) or {}
    out = {}
    for name, e in header.items():
        try:
            dtype, shape, (b, e_) = e["dtype"], [int(d) for d in e["shape"]], e["data_offsets"]
        except (KeyError, TypeError, ValueError):
            bad("tensor '%s' lacks dtype, shape or data_offsets" % name)
        if dtype not in _DTYPES and dtype != "BF16":
            bad("tensor '%s' has dtype %s" % (name, dtype))
        size = 2 if dtype == "BF16" else np.dtype(_DTYPES[dtype]).itemsize
        count = int(np.prod(shape)) if shape else 1
        if not (0 <= b <= e_ <= len(body)) or e_ - b != count * size:
            bad("tensor '%s' %s %s has data_offsets [%s, %s] in a %d-byte body" %
                (name, dtype, shape, b, e_, len(body)))
        raw = body[b:e_]
        if dtype == "BF16":
            arr = (np.frombuffer(raw, dtype="<u2").astype(np.uint32) << 16).view(np.float32)
        else:
            arr = np.frombuffer(raw, dtype=np.dtype(_DTYPES[dtype]).newbyteorder("<"))
            arr = arr.astype(np.float32 if arr.dtype.kind == "f" else np.int64)
        out[name] = arr.reshape(shape)
    return out, metadata


def read(path):
    """-> (dict name -> float32/int64 torch tensor, metadata dict)."""
    import torch
    arrays, metadata = read_arrays(path)
    return {k: torch.from_numpy(v.copy()) for k, v in arrays.items()}, metadata
