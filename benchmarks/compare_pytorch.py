#!/usr/bin/python3
"""Times lookaround against PyTorch on the same work, side by side in one run.

Each comparison is one function taking the parsed arguments; main runs all of them, or those
named on the command line:
    /usr/bin/python3 benchmarks/compare_pytorch.py                 # every comparison
    /usr/bin/python3 benchmarks/compare_pytorch.py layers          # just the layer table
    /usr/bin/python3 benchmarks/compare_pytorch.py layers --only sense.conv2 decode.deconv3

"train_step": one phase-2 training iteration of the whole network (B = 32, T = 4), against
benchmarks/train_step (see benchmarks/pytorch_train_step.py).

"layers": forward + backward (input gradient included) of every layer of the published
network at batch 32. Ours comes from the Google Benchmark program benchmarks/layers
(bench_layers, built with -DLOOKAROUND_BUILD_BENCHMARKS=ON), median of its repetitions;
PyTorch's is the median of several timed runs after a warm-up, with torch.set_num_threads(1)
and (2), and the better of the two counts. The machine is shared and noisy, so each layer is
timed in both right after the other.

Needs Debian's python3-torch (run with /usr/bin/python3).
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import time

import torch
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

ROOT = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_LAYER_BINARY = ROOT / "build" / "benchmarks" / "layers" / "bench_layers"
BATCH = 32


# --- which BLAS PyTorch runs with --------------------------------------------------------------

def torch_blas_report():
    """Lines saying what BLAS PyTorch was built against and which BLAS library this process
    actually loaded (Debian's python3-torch calls libblas.so.3, whichever the alternatives
    system points at: OpenBLAS from libopenblas0-pthread, or the slow reference BLAS)."""
    lines = []
    import re
    config = torch.__config__.show()
    keys = ("BLAS_INFO", "LAPACK_INFO", "USE_MKLDNN", "USE_OPENMP")
    found = ["%s=%s" % (k, m.group(1)) for k in keys
             for m in [re.search(k + r"=([^,\s]+)", config)] if m]
    found.append("mkldnn available=%s" % torch.backends.mkldnn.is_available())
    lines.append("  build: " + ", ".join(found))
    parallel = [l.strip() for l in torch.__config__.parallel_info().splitlines()
                if l.strip().startswith(("ATen", "at::get_num_threads", "OpenMP", "Intra-op",
                                         "MKL", "std::thread"))]
    lines += ["  parallel: " + l for l in parallel]
    a = torch.randn(64, 64)
    (a @ a).sum().item()  # makes sure the BLAS is loaded and used
    loaded = set()
    with open("/proc/self/maps") as maps:
        for entry in maps:
            path = entry.split()[-1] if "/" in entry else ""
            name = path.rsplit("/", 1)[-1]
            if any(k in name for k in ("blas", "mkl", "lapack", "blis")):
                loaded.add(path)
    for path in sorted(loaded):
        resolved = str(pathlib.Path(path).resolve())
        lines.append("  loaded: " + path + ("" if resolved == path else " -> " + resolved))
    if not any("openblas" in p or "mkl" in p or "blis" in p for p in loaded):
        lines.append("  WARNING: no optimised BLAS loaded (the reference BLAS is ~10x slower); "
                     "install libopenblas0-pthread (scripts/setup-benchmarks.sh)")
    return lines


# --- timing helpers ---------------------------------------------------------------------------

def torch_median_seconds(step, threads, min_run_seconds=0.2, runs=5):
    """Median seconds per call of step() with `threads` intra-op threads, after a warm-up.
    Each timed run repeats step() for at least min_run_seconds."""
    torch.set_num_threads(threads)
    step()  # warm-up, as lookaround_bench_train_step's three untimed iterations
    start = time.perf_counter()
    step()
    step()
    once = (time.perf_counter() - start) / 2
    repeat = max(1, int(min_run_seconds / max(once, 1e-9)))
    if once > 1.0:  # very slow kernels: fewer runs keep the table finishing in minutes
        runs = min(runs, 3)
    samples = []
    for _ in range(runs):
        start = time.perf_counter()
        for _ in range(repeat):
            step()
        samples.append((time.perf_counter() - start) / repeat)
    return statistics.median(samples)


def ours_median(binary, name, repetitions=5, min_time=0.2):
    """Median real time (seconds) and GFLOP/s counter of one Google Benchmark of `binary`."""
    pattern = "^" + name.replace(".", "\\.") + "(/|$)"
    out = subprocess.run(
        [str(binary), "--benchmark_filter=" + pattern, "--benchmark_format=json",
         "--benchmark_repetitions=%d" % repetitions, "--benchmark_min_time=%g" % min_time,
         "--benchmark_report_aggregates_only=true"],
        check=True, capture_output=True, text=True).stdout
    for run in json.loads(out)["benchmarks"]:
        if run.get("aggregate_name") == "median":
            scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[run["time_unit"]]
            return run["real_time"] * scale, run.get("GFLOP/s", 0.0)
    raise RuntimeError("benchmark %s not found in %s" % (name, binary))


def ours_fp32_peak(binary):
    """The FP32 peak (GFLOP/s) bench_layers measures on its own threads (its fp32.peak entry)."""
    out = subprocess.run([str(binary), "--benchmark_filter=^fp32\\.peak", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    runs = json.loads(out)["benchmarks"]
    return max(r.get("GFLOP/s", 0.0) for r in runs) if runs else 0.0


HEADER = "%-22s %9s %9s %9s %9s %9s %8s %8s %8s" % (
    "layer", "ours ms", "torch1 ms", "torch2 ms", "best ms", "ours/best", "GFLOP/s",
    "torch", "of peak")


def format_row(name, ours, t1, t2, gflops=0.0, peak=0.0):
    """One table row from seconds: ours, PyTorch with 1 and with 2 threads; our GFLOP/s, the
    same flops at PyTorch's best time, and our share of the measured peak."""
    best = min(t1, t2)
    torch_gflops = gflops * ours / best if best > 0 else 0.0
    share = "%7.1f%%" % (100 * gflops / peak) if peak > 0 else "%8s" % "-"
    return "%-22s %9.3f %9.3f %9.3f %9.3f %9.2f %8.1f %8.1f %s" % (
        name, ours * 1e3, t1 * 1e3, t2 * 1e3, best * 1e3, ours / best, gflops, torch_gflops,
        share)


def markdown_table(rows, peak):
    """docs/speed.md's per-layer table from the rows compare_layers measured."""
    lines = ["| layer | ours ms | PyTorch best ms (threads) | PyTorch / ours | ours GFLOP/s | "
             "PyTorch GFLOP/s | ours, share of peak |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for name, ours, t1, t2, gflops in rows:
        best = min(t1, t2)
        lines.append("| %s | %.3f | %.3f (%d) | %.2f | %.1f | %.1f | %.1f %% |" % (
            name, ours * 1e3, best * 1e3, 1 if t1 <= t2 else 2, best / ours, gflops,
            gflops * ours / best, 100 * gflops / peak if peak > 0 else 0.0))
    return "\n".join(lines)


# --- comparison: layers -----------------------------------------------------------------------

def layer_steps():
    """name -> a function building a forward+backward step of the PyTorch layer, in the order
    and under the names of benchmarks/layers/bench_layers.cpp."""
    nn = torch.nn

    def module_step(module, in_shape):
        def build():
            torch.manual_seed(0)
            x = torch.randn(BATCH, *in_shape, requires_grad=True)
            y = module(x)
            dy = torch.randn_like(y)

            def step():
                module(x).backward(dy)
            return step
        return build

    def lstm_step():
        torch.manual_seed(0)
        lstm = nn.LSTM(256, 256)
        x = torch.randn(1, BATCH, 256, requires_grad=True)
        h = torch.randn(1, BATCH, 256, requires_grad=True)
        c = torch.randn(1, BATCH, 256, requires_grad=True)
        dh = torch.randn(1, BATCH, 256)

        def step():
            out, _ = lstm(x, (h, c))
            out.backward(dh)
        return step

    def attention_step(tokens, embed, heads):
        def build():
            torch.manual_seed(0)
            mha = nn.MultiheadAttention(embed, heads, batch_first=True)
            x = torch.randn(BATCH, tokens, embed, requires_grad=True)
            dy = torch.randn(BATCH, tokens, embed)

            def step():  # need_weights, as ours always returns the head-averaged map
                mha(x, x, x, need_weights=True)[0].backward(dy)
            return step
        return build

    def deconv(cin, cout):
        return nn.ConvTranspose2d(cin, cout, 5, 2, 2, 1)

    return {
        "sense.conv1": module_step(nn.Conv2d(3, 32, 5, 1, 2), (3, 32, 32)),
        "sense.pool1": module_step(nn.MaxPool2d(3, 2), (32, 32, 32)),
        "sense.relu1": module_step(nn.ReLU(), (32 * 15 * 15,)),
        "sense.conv2": module_step(nn.Conv2d(32, 32, 5, 1, 2), (32, 15, 15)),
        "sense.pool2": module_step(nn.AvgPool2d(3, 2), (32, 15, 15)),
        "sense.conv3": module_step(nn.Conv2d(32, 64, 5, 1, 2), (32, 7, 7)),
        "sense.pool3": module_step(nn.AvgPool2d(3, 2), (64, 7, 7)),
        "sense.fc": module_step(nn.Linear(576, 256), (576,)),
        "proprio.fc": module_step(nn.Linear(3, 16), (3,)),
        "fuse.fc1": module_step(nn.Linear(272, 256), (272,)),
        "fuse.fc2": module_step(nn.Linear(256, 256), (256,)),
        "fuse.bn": module_step(nn.BatchNorm1d(256), (256,)),
        "aggregate.lstm_step": lstm_step,
        "act.fc1": module_step(nn.Linear(261, 128), (261,)),
        "act.fc2": module_step(nn.Linear(128, 128), (128,)),
        "act.bn": module_step(nn.BatchNorm1d(128), (128,)),
        "act.fc3": module_step(nn.Linear(128, 25), (128,)),
        "decode.bn": module_step(nn.BatchNorm1d(256), (256,)),
        "decode.fc": module_step(nn.Linear(256, 1024), (256,)),
        "decode.lrelu0": module_step(nn.LeakyReLU(0.2), (1024,)),
        "decode.deconv1": module_step(deconv(64, 256), (64, 4, 4)),
        "decode.deconv2": module_step(deconv(256, 128), (256, 8, 8)),
        "decode.deconv3": module_step(deconv(128, 96), (128, 16, 16)),
        "decode.lrelu3": module_step(nn.LeakyReLU(0.8), (96 * 32 * 32,)),
        "mae.attn": attention_step(16, 128, 4),
    }


def compare_layers(args):
    binary = pathlib.Path(args.layer_binary)
    if not binary.exists():
        sys.exit("no %s: build it with -DLOOKAROUND_BUILD_BENCHMARKS=ON "
                 "(cmake --build <dir> --target bench_layers) or pass --layer-binary" % binary)
    steps = layer_steps()
    names = args.only or list(steps)
    unknown = [n for n in names if n not in steps]
    if unknown:
        sys.exit("unknown layers: %s" % ", ".join(unknown))
    peak = ours_fp32_peak(binary)
    rows = []
    print("layers: forward + backward at batch 32 (%s; PyTorch %s); FP32 peak of our threads "
          "%.1f GFLOP/s (FMA loop); GFLOP/s counts the multiply-adds of forward, weight and "
          "input gradient" % (binary, torch.__version__, peak))
    print(HEADER, flush=True)
    for name in names:
        ours, gflops = ours_median(binary, name, args.repetitions)
        step = steps[name]()
        t1 = torch_median_seconds(step, 1)
        t2 = torch_median_seconds(step, 2)
        rows.append((name, ours, t1, t2, gflops))
        print(format_row(name, ours, t1, t2, gflops, peak), flush=True)
    total = [sum(r[k] for r in rows) for k in (1, 2, 3)]
    print("%-22s %9.3f %9.3f %9.3f %9.3f %9.2f" % (
        "sum", total[0] * 1e3, total[1] * 1e3, total[2] * 1e3, min(total[1], total[2]) * 1e3,
        total[0] / min(total[1], total[2])))
    if args.markdown:
        print("\n" + markdown_table(rows, peak))
    return rows


def compare_train_step(args):
    from pytorch_train_step import compare_train_step as run
    return run(args, torch_median_seconds)


COMPARISONS = {
    "layers": compare_layers,
    "train_step": compare_train_step,
}


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("comparisons", nargs="*", metavar="COMPARISON",
                        help="any of: %s (default: all)" % ", ".join(COMPARISONS))
    parser.add_argument("--layer-binary", default=str(DEFAULT_LAYER_BINARY),
                        help="the bench_layers program (default: %(default)s)")
    parser.add_argument("--train-step-binary",
                        default=str(ROOT / "build" / "benchmarks" / "train_step" /
                                    "lookaround_bench_train_step"),
                        help="the lookaround_bench_train_step program (default: %(default)s)")
    parser.add_argument("--only", nargs="+", metavar="LAYER",
                        help="layers comparison: just these layers")
    parser.add_argument("--markdown", action="store_true",
                        help="layers comparison: also print the table as Markdown (README's)")
    parser.add_argument("--repetitions", type=int, default=5,
                        help="Google Benchmark repetitions per layer (default: %(default)s)")
    args = parser.parse_args(argv[1:])
    unknown = [c for c in args.comparisons if c not in COMPARISONS]
    if unknown:
        parser.error("unknown comparisons: %s" % ", ".join(unknown))
    print("PyTorch %s BLAS:" % torch.__version__)
    print("\n".join(torch_blas_report()), flush=True)
    for name in args.comparisons or list(COMPARISONS):
        COMPARISONS[name](args)


if __name__ == "__main__":
    main(sys.argv)
