#!/usr/bin/python3
"""Exports a lookaround policy (a safetensors file of lookaround's export: `lookaround_weights
export`, or what `lookaround_weights export-onnx` hands over) as an ONNX model, built with
python3-onnx's onnx.helper and checked by onnx.checker. Needs numpy and python3-onnx only.

    /usr/bin/python3 tools/weights/export_onnx.py IN.safetensors OUT.onnx [--part act|step]
    /usr/bin/python3 tools/weights/export_onnx.py --check FILE.onnx

One glimpse of the deployed Agent, in evaluation mode, any batch size (dimension "batch"):
  inputs   view (batch, C, H, W)   raw pixel values 0-255 as float; the graph subtracts the
                                   file's channel mean and divides by 255, as Agent::observe
           proprioception (batch, 3)  (d_elevation, d_azimuth, elevation)
           time (batch, 1)            the glimpse's index t, 0 first
           h, c (batch, 256)          the LSTM state after the previous glimpse (zeros first)
  outputs  logits (batch, A), probabilities (batch, A), value (batch, 1), h_out, c_out
           --part step adds prediction (batch, N*M*C*H*W): the viewgrid in the agent's frame,
           in the preprocessed scale (Agent::prediction)
The network is the one of the default ModelOptions (temperature 1, no pole or revisit prior, ACT
seeing [h, proprioception, t]); a file needing another (a 261-wide ACT, a 517-wide critic) is
refused by name. Opset 13, IR version 8."""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from weights.safetensors_io import SafetensorsError, read_arrays  # noqa: E402

OPSET, IR_VERSION, HIDDEN = 13, 8, 256


class ExportError(Exception):
    pass


def _onnx():
    try:
        import onnx
        from onnx import helper, numpy_helper, TensorProto
    except ImportError:
        raise ExportError("python3-onnx is not installed (apt-get install python3-onnx)")
    return onnx, helper, numpy_helper, TensorProto


class Graph:
    def __init__(self, sd):
        self.onnx, self.h, self.nh, self.tp = _onnx()
        self.sd, self.nodes, self.inits, self.count = sd, [], [], 0

    def w(self, name, array=None):
        """An initializer: the file's tensor `name`, or `array` under that name."""
        a = self.sd[name] if array is None else array
        self.inits.append(self.nh.from_array(np.ascontiguousarray(a, np.float32), name))
        return name

    def const_i64(self, name, values):
        self.inits.append(self.nh.from_array(np.asarray(values, np.int64), name))
        return name

    def op(self, kind, inputs, out=None, **attrs):
        self.count += 1
        out = out or "%s_%d" % (kind.lower(), self.count)
        self.nodes.append(self.h.make_node(kind, inputs, [out], name="n%d_%s" % (self.count, kind),
                                           **attrs))
        return out

    def linear(self, x, layer):
        return self.op("Gemm", [x, self.w(layer + ".weight"), self.w(layer + ".bias")], transB=1)

    def batchnorm(self, x, layer):
        return self.op("BatchNormalization",
                       [x, self.w(layer + ".weight"), self.w(layer + ".bias"),
                        self.w(layer + ".running_mean"), self.w(layer + ".running_var")],
                       epsilon=1e-5)

    def head(self, x, name):
        """PolicyHead: Linear, ReLU, Linear, ReLU, BatchNorm1d, Linear (act.*, critic.*)."""
        y = self.op("Relu", [self.linear(x, name + ".0")])
        y = self.op("Relu", [self.linear(y, name + ".2")])
        return self.linear(self.batchnorm(y, name + ".4"), name + ".5")


def _need(sd, name, shape=None):
    if name not in sd:
        raise ExportError("missing tensor '%s': not lookaround's export of the published network "
                          "(write one with lookaround_weights export or import)" % name)
    if shape is not None and tuple(sd[name].shape) != tuple(shape):
        raise ExportError("tensor '%s' is %s, expected %s" % (name, list(sd[name].shape), list(shape)))
    if sd[name].dtype != np.float32 and not name.endswith("num_batches_tracked"):
        raise ExportError("tensor '%s' is not a float tensor" % name)
    if not np.all(np.isfinite(sd[name])):
        raise ExportError("tensor '%s' holds NaN or infinity" % name)
    return sd[name]


def build(sd, meta, part="act"):
    onnx, helper, _, TP = _onnx()
    conv0 = _need(sd, "sense_im.0.weight")
    if conv0.ndim != 4:
        raise ExportError("tensor 'sense_im.0.weight' is %s, expected a 4-D convolution"
                          % list(conv0.shape))
    C = conv0.shape[1]
    convs = 0
    while "sense_im.%d.weight" % (3 * convs) in sd and sd["sense_im.%d.weight" % (3 * convs)].ndim == 4:
        convs += 1
    H = 4 << convs
    ups = 0
    while "decode.%d.weight" % (4 + 2 * ups) in sd:
        ups += 1
    if ups != convs:
        raise ExportError("%d SENSE convolutions but %d DECODE up-convolutions" % (convs, ups))
    maps = _need(sd, "decode.%d.weight" % (2 + 2 * ups)).shape[1]
    A = _need(sd, "act.5.weight").shape[0]
    for head in ("act", "critic"):
        width = _need(sd, head + ".0.weight").shape[1]
        if width != HIDDEN + 4:
            raise ExportError(
                "%s.0.weight is 128x%d: the ONNX export covers the default network (128x260: h, "
                "proprioception, t); %s" % (head, width, {
                    259: "import the file first (lookaround_weights import) to map it",
                    261: "act_on_azimuth needs the azimuth input, not exported",
                    517: "the full-observation critic is not exported"}.get(width, "unsupported")))
    if "mean" not in meta:
        raise ExportError("no channel mean recorded (metadata 'mean'): give it with --mean")
    try:
        mean = np.array([float(x) for x in meta["mean"].split(",")], np.float32)
    except ValueError:
        raise ExportError("bad channel mean '%s'" % meta["mean"])
    if mean.size != C:
        raise ExportError("channel mean '%s' has %d values, the views %d channels"
                          % (meta["mean"], mean.size, C))
    normalize = meta.get("normalize_decoder_input", "true") in ("true", "1")

    g = Graph(sd)
    # SENSE: (x - mean) / 255, Conv-MaxPool-ReLU, then (Conv-ReLU-AvgPool) per further stage.
    x = g.op("Div", [g.op("Sub", ["view", g.w("pixel_mean", mean.reshape(1, C, 1, 1))]),
                     g.w("pixel_scale", np.array([255.0], np.float32))])
    for s in range(convs):
        name = "sense_im.%d" % (3 * s)
        _need(sd, name + ".bias")
        x = g.op("Conv", [x, g.w(name + ".weight"), g.w(name + ".bias")], kernel_shape=[5, 5],
                 pads=[2, 2, 2, 2])
        if s == 0:
            x = g.op("Relu", [g.op("MaxPool", [x], kernel_shape=[3, 3], strides=[2, 2])])
        else:
            x = g.op("AveragePool", [g.op("Relu", [x])], kernel_shape=[3, 3], strides=[2, 2])
    x = g.op("Relu", [g.linear(g.op("Flatten", [x], axis=1), "sense_im.%d" % (3 * convs + 1))])
    pro = g.op("Relu", [g.linear("proprioception", "sense_pro.0")])
    f = g.op("Relu", [g.linear(g.op("Concat", [x, pro], axis=1), "fuse.0")])
    f = g.batchnorm(g.linear(f, "fuse.2"), "fuse.3")
    # The LSTM: PyTorch's gates (i, f, g, o) in ONNX's order (i, o, f, c).
    def gates(a):
        i, f_, c, o = np.split(a, 4, axis=0)
        return np.concatenate([i, o, f_, c], axis=0)
    W = gates(_need(sd, "aggregate.weight_ih_l0", (4 * HIDDEN, HIDDEN)))[None]
    R = gates(_need(sd, "aggregate.weight_hh_l0", (4 * HIDDEN, HIDDEN)))[None]
    B = np.concatenate([gates(_need(sd, "aggregate.bias_ih_l0", (4 * HIDDEN,))),
                        gates(_need(sd, "aggregate.bias_hh_l0", (4 * HIDDEN,)))])[None]
    axis0 = g.const_i64("axis0", [0])
    lstm_inputs = [g.op("Unsqueeze", [f, axis0]), g.w("lstm_W", W), g.w("lstm_R", R),
                   g.w("lstm_B", B), "", g.op("Unsqueeze", ["h", axis0]),
                   g.op("Unsqueeze", ["c", axis0])]
    g.nodes.append(helper.make_node("LSTM", lstm_inputs, ["lstm_Y", "lstm_h", "lstm_c"],
                                    name="aggregate", hidden_size=HIDDEN))
    h = g.op("Squeeze", ["lstm_h", axis0], out="h_out")
    g.op("Squeeze", ["lstm_c", axis0], out="c_out")
    # ACT and the critic see [h, proprioception, t].
    act_in = g.op("Concat", [h, "proprioception", "time"], axis=1)
    logits = g.op("Identity", [g.head(act_in, "act")], out="logits")
    g.op("Softmax", [logits], out="probabilities", axis=1)
    g.op("Identity", [g.head(act_in, "critic")], out="value")
    outputs = [("logits", [A]), ("probabilities", [A]), ("value", [1]), ("h_out", [HIDDEN]),
               ("c_out", [HIDDEN])]
    if part == "step":
        d = h
        if normalize:  # F.normalize(h, p=1): h / max(sum |h|, 1e-12)
            n = g.op("Max", [g.op("ReduceL1", [h], axes=[1], keepdims=1),
                             g.w("l1_eps", np.array([1e-12], np.float32))])
            d = g.op("Div", [h, n])
        d = g.op("LeakyRelu", [g.linear(g.batchnorm(d, "decode.0"), "decode.1")], alpha=0.2)
        d = g.op("Reshape", [d, g.const_i64("to_maps", [-1, 64, 4, 4])])
        for k in range(ups):
            name = "decode.%d" % (4 + 2 * k)
            _need(sd, name + ".bias")
            d = g.op("ConvTranspose", [d, g.w(name + ".weight"), g.w(name + ".bias")],
                     kernel_shape=[5, 5], strides=[2, 2], pads=[2, 2, 2, 2], output_padding=[1, 1])
            d = g.op("LeakyRelu", [d], alpha=0.8 if k == ups - 1 else 0.2)
        g.op("Reshape", [d, g.const_i64("to_rows", [0, -1])], out="prediction")
        outputs.append(("prediction", [maps * H * H]))
    elif part != "act":
        raise ExportError("--part is act or step, not '%s'" % part)

    def value_info(name, dims):
        return helper.make_tensor_value_info(name, TP.FLOAT, ["batch"] + dims)
    inputs = [value_info("view", [C, H, H]), value_info("proprioception", [3]),
              value_info("time", [1]), value_info("h", [HIDDEN]), value_info("c", [HIDDEN])]
    graph = helper.make_graph(g.nodes, "lookaround_" + part, inputs,
                              [value_info(n, d) for n, d in outputs], g.inits)
    model = helper.make_model(graph, producer_name="lookaround",
                              opset_imports=[helper.make_opsetid("", OPSET)])
    model.ir_version = IR_VERSION
    props = {"part": part, "channels": str(C), "view_size": str(H), "decoder_maps": str(maps),
             "actions": str(A), "mean": meta["mean"],
             "normalize_decoder_input": "true" if normalize else "false"}
    for k in ("source", "geometry"):
        if k in meta:
            props[k] = meta[k]
    helper.set_model_props(model, props)
    onnx.checker.check_model(model, full_check=True)
    return model


def check(path):
    """onnx.checker on a file; a damaged or foreign file gets a named error."""
    import warnings
    onnx = _onnx()[0]
    try:
        with warnings.catch_warnings():  # protobuf warns about a damaged file before it fails
            warnings.simplefilter("ignore")
            model = onnx.load(path)
    except Exception as e:  # protobuf's DecodeError, or an OSError
        raise ExportError("%s: not an ONNX model (%s)" % (path, e))
    if not model.graph.node:
        raise ExportError("%s: not an ONNX model (no graph)" % path)
    try:
        onnx.checker.check_model(model, full_check=True)
    except Exception as e:
        raise ExportError("%s: onnx.checker refuses it: %s" % (path, e))
    return model


def export(src, dst, part="act", mean=None):
    try:
        sd, meta = read_arrays(src)
    except (SafetensorsError, OSError) as e:
        raise ExportError(str(e))
    if mean:
        meta["mean"] = mean
    try:
        model = build(sd, meta, part)
    except ExportError as e:
        raise ExportError("%s: %s" % (src, e))
    tmp = dst + ".tmp"
    _onnx()[0].save(model, tmp)
    os.replace(tmp, dst)
    check(dst)
    return model


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("src", nargs="?")
    p.add_argument("dst", nargs="?")
    p.add_argument("--part", default="act", choices=("act", "step"))
    p.add_argument("--mean", help="channel means, comma-separated (0-255), if the file has none")
    p.add_argument("--check", metavar="FILE.onnx", help="run onnx.checker on a file")
    a = p.parse_args(argv)
    try:
        if a.check:
            m = check(a.check)
            print("%s: onnx.checker accepts it (IR %d, opset %d, inputs %s, outputs %s)" % (
                a.check, m.ir_version, m.opset_import[0].version,
                [i.name for i in m.graph.input], [o.name for o in m.graph.output]))
        elif a.src and a.dst:
            m = export(a.src, a.dst, a.part, a.mean)
            print("wrote %s: %s part, %d nodes, opset %d, checked by onnx.checker" % (
                a.dst, a.part, len(m.graph.node), OPSET))
        else:
            p.error("give IN.safetensors OUT.onnx, or --check FILE.onnx")
    except ExportError as e:
        print("export_onnx: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
