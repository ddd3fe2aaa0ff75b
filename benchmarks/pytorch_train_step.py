"""The "train_step" comparison of compare_pytorch.py: one phase-2 training iteration of the
published network (B = 32, T = 4, sun360 shapes, SENSE and FUSE frozen, reconstruction loss
summed over glimpses plus actor-critic with entropy, gradient clipping at 10, Adam with weight
decay) in PyTorch with 1 and 2 threads, against benchmarks/train_step (lookaround), which runs the
same iteration. Both are timed in the same run, one right after the other."""
import pathlib
import re
import resource
import subprocess
import sys

import torch
import torch.nn.functional as F

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
from fixtures.model import PublishedNetwork  # noqa: E402  (the network of tests' parity fixture)

DEFAULT_TRAIN_STEP_BINARY = ROOT / "build" / "benchmarks" / "train_step" / "lookaround_bench_train_step"


def published_iteration():
    """Returns a callable running one training iteration of the published network."""
    N, M, C, A, B, T = 4, 8, 3, 25, 32, 4
    torch.manual_seed(0)
    net = PublishedNetwork(N, M, C, A)
    for module in (net.sense_im, net.sense_pro, net.fuse):
        for p in module.parameters():
            p.requires_grad_(False)
    params = [p for p in net.parameters() if p.requires_grad]
    opt = torch.optim.Adam(params, lr=1e-4, weight_decay=1e-6)
    views = torch.rand(B, N, M, C, 32, 32) - 0.5
    net.train()

    def step():
        hidden = (torch.zeros(1, B, 256), torch.zeros(1, B, 256))
        e = torch.randint(0, N, (B,))
        a = torch.randint(0, M, (B,))
        target = views.reshape(B, -1)
        pro = torch.stack([torch.zeros(B), torch.zeros(B), e.float()], dim=1)
        loss = 0.0
        log_probs, values, entropies = [], [], []
        for t in range(T):
            probs, value, decoded, hidden = net(views[torch.arange(B), e, a], pro, t, hidden)
            err = ((decoded.reshape(B, -1) - target) ** 2).mean(dim=1)
            loss = loss + err.mean()
            if t < T - 1:
                act = probs.multinomial(1)[:, 0]
                log_probs.append((probs[torch.arange(B), act] + 1e-7).log())
                entropies.append(-(probs * (probs + 1e-7).log()).sum(dim=1))
                values.append(value[:, 0])
                de, da = act // 5 - 2, act % 5 - 2
                new_e = (e + de).clamp(0, N - 1)
                pro = torch.stack([(new_e - e).float(), da.float(), new_e.float()], dim=1)
                e, a = new_e, (a + da) % M
        R = -err.detach()
        for t in reversed(range(T - 1)):
            adv = R - values[t].detach()
            loss = loss - (log_probs[t] * adv).mean() + 1e-2 * ((R - values[t]) ** 2).mean() \
                - 1e-4 * entropies[t].mean()
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, 10)
        opt.step()

    return step


def published_act_step():
    """Returns a callable running one act-only glimpse of the published network at batch 1 in
    evaluation mode without autograd: SENSE, FUSE, the LSTM and ACT, no DECODE (what
    lookaround's act_step_ms times)."""
    N, M, C, A = 4, 8, 3, 25
    torch.manual_seed(0)
    net = PublishedNetwork(N, M, C, A)
    net.eval()
    view = torch.rand(1, C, 32, 32) - 0.5
    pro = torch.tensor([[0.0, 0.0, 1.0]])
    hidden = (torch.zeros(1, 1, 256), torch.zeros(1, 1, 256))

    def step():
        with torch.no_grad():
            x = net.fuse(torch.cat([net.sense_im(view), net.sense_pro(pro)], dim=1))
            _, state = net.aggregate(x.unsqueeze(0), hidden)
            h = state[0][0]
            act_in = torch.cat([h, pro, torch.ones(1, 1)], dim=1)
            return F.softmax(net.act(act_in), dim=1)

    return step


def peak_memory_mib():
    """This process's peak resident memory (VmHWM; ru_maxrss where /proc is missing, which
    Linux keeps across exec and so can carry a parent's size)."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def compare_train_step(args, torch_median_seconds):
    binary = pathlib.Path(args.train_step_binary)
    if not binary.exists():
        sys.exit("no %s: build it with -DLOOKAROUND_BUILD_BENCHMARKS=ON "
                 "(--target lookaround_bench_train_step) or pass --train-step-binary" % binary)
    out = subprocess.run([str(binary), "--repeats", "5"], check=True, capture_output=True,
                         text=True).stdout
    ours = float(re.search(r"train_step_seconds ([0-9.]+)", out).group(1))
    act_ms = float(re.search(r"act_step_ms ([0-9.]+)", out).group(1))
    # bf16 DECODE in a second process (the first one's peak memory stays fp32's alone); it
    # alternates fp32 and bf16 rounds itself, so its ratio is side by side too.
    bf16_out = subprocess.run([str(binary), "--repeats", "6", "--bf16", "--no-peak"], check=True,
                              capture_output=True, text=True).stdout
    bf16_figures = dict(re.findall(r"^(\w+) ([0-9.]+)$", bf16_out, re.M))
    step = published_iteration()
    t1 = torch_median_seconds(step, 1, min_run_seconds=0.0, runs=5)
    t2 = torch_median_seconds(step, 2, min_run_seconds=0.0, runs=5)
    best = min(t1, t2)
    act = published_act_step()
    a1 = torch_median_seconds(act, 1, runs=9) * 1e3
    a2 = torch_median_seconds(act, 2, runs=9) * 1e3
    print("train_step: one iteration, B=32, T=4, sun360 (PyTorch %s)" % torch.__version__)
    print("  lookaround %.3f s   PyTorch 1 thread %.3f s, 2 threads %.3f s   ratio ours/best %.2f"
          % (ours, t1, t2, ours / best))
    print("  PyTorch's best / lookaround: x%.2f" % (best / ours))
    if "train_step_bf16_seconds" in bf16_figures:
        bf16 = float(bf16_figures["train_step_bf16_seconds"])
        print("  lookaround with bf16 DECODE %.3f s (fp32 %s s in the same process, x%s): "
              "PyTorch's best / lookaround bf16: x%.2f%s"
              % (bf16, bf16_figures["train_step_seconds"], bf16_figures["bf16_speedup"],
                 best / bf16, "" if "bf16_note" not in bf16_out else " (emulated: no AVX512_BF16)"))
    print("  act-only glimpse (batch 1): lookaround %.3f ms   PyTorch 1 thread %.3f ms, "
          "2 threads %.3f ms: PyTorch's best / lookaround x%.2f"
          % (act_ms, a1, a2, min(a1, a2) / act_ms))
    figures = dict(re.findall(r"^(\w+) ([0-9.]+)$", out, re.M))
    if "share_of_peak" in figures:
        print("  lookaround %s GFLOP/s = %.0f %% of the FP32 peak an FMA loop reaches in its "
              "process (%s GFLOP/s)" % (figures["train_step_gflops"],
                                        100 * float(figures["share_of_peak"]),
                                        figures["fp32_peak_gflops"]))
    # Peak resident memory of each process; PyTorch's includes ~230 MiB that importing it and
    # running one small matmul already take on this machine.
    torch_peak_mib = peak_memory_mib()
    print("  peak memory: lookaround %s MiB, this PyTorch process %.0f MiB"
          % (figures.get("peak_memory_mib", "?"), torch_peak_mib), flush=True)
    return ours, t1, t2
