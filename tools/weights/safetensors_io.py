"""Minimal safetensors reader and writer (the format of DESIGN.md §11), so tools/ need only
PyTorch and numpy: Debian packages no python3-safetensors."""
import json
import struct

import numpy as np
import torch

_DTYPES = {"F32": np.float32, "F64": np.float64, "F16": np.float16, "I64": np.int64,
           "I32": np.int32, "U8": np.uint8}


def _bf16_bytes(t):
    """float32 tensor -> bfloat16 bytes (round to nearest even, as torch does)."""
    return t.detach().to(torch.bfloat16).view(torch.int16).numpy().astype("<i2").tobytes()


def write(path, tensors, metadata=None, dtypes=None):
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


def read(path):
    """-> (dict name -> float32/int64 torch tensor, metadata dict)."""
    with open(path, "rb") as f:
        data = f.read()
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8:8 + n])
    body = data[8 + n:]
    metadata = header.pop("__metadata__", {})
    out = {}
    for name, e in header.items():
        b, e_ = e["data_offsets"]
        raw = body[b:e_]
        if e["dtype"] == "BF16":
            ints = np.frombuffer(raw, dtype="<u2").astype(np.uint32) << 16
            arr = ints.view(np.float32)
        else:
            arr = np.frombuffer(raw, dtype=np.dtype(_DTYPES[e["dtype"]]).newbyteorder("<"))
            if arr.dtype.kind == "f":
                arr = arr.astype(np.float32)
        out[name] = torch.from_numpy(arr.copy().reshape(e["shape"]))
    return out, metadata
