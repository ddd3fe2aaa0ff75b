"""A small PyTorch policy trained with REINFORCE against lookaround.VecEnv, rewarded by our
pretrained completion model's error reduction (the library's reward): a user-written policy
learning what ours learns. PyTorch is this example's dependency only (Debian: python3-torch).

    PYTHONPATH=build/python python3 examples/python/reinforce_vecenv.py \
        --model runs/sun360/rnd_actions_best.ckpt --iterations 200
"""

import argparse

import numpy as np
import torch
from torch import nn

import lookaround

p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
p.add_argument("--model", required=True, help="completion model (checkpoint or safetensors)")
p.add_argument("--data", help="dataset file (.lkd / .h5); default: procedural scenes")
p.add_argument("--iterations", type=int, default=200)
p.add_argument("--batch", type=int, default=64)
p.add_argument("--glimpses", type=int, default=4)
p.add_argument("--lr", type=float, default=3e-3)
p.add_argument("--seed", type=int, default=1)
args = p.parse_args()

torch.manual_seed(args.seed)
model = lookaround.Model.load(args.model)
data = lookaround.load(args.data) if args.data else lookaround.scenes(
    train=256, val=0, test=0, seed=args.seed, geometry=model.geometry)
env = lookaround.VecEnv(data, batch=args.batch, glimpses=args.glimpses, seed=args.seed,
                        model=model, reward="error_reduction")
C, H, W = env.single_observation_space["view"].shape
A = env.single_action_space.n


class Policy(nn.Module):
    """Pooled glimpse + proprioception + time -> action logits (no memory: a user's choice)."""

    def __init__(self):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(C * 16 + 3 + 1, 64), nn.ReLU(), nn.Linear(64, A))

    def forward(self, obs):
        view = torch.from_numpy(obs["view"])
        pooled = nn.functional.adaptive_avg_pool2d(view, 4).flatten(1)
        extra = torch.from_numpy(np.c_[obs["proprioception"], obs["t"]]).float()
        return self.net(torch.cat([pooled, extra], 1))


policy = Policy()
opt = torch.optim.Adam(policy.parameters(), lr=args.lr)
for it in range(1, args.iterations + 1):
    obs, info = env.reset()
    first = info["error"].mean()
    log_probs, rewards = [], []
    for t in range(args.glimpses - 1):
        dist = torch.distributions.Categorical(logits=policy(obs))
        action = dist.sample()
        obs, reward, terminated, truncated, info = env.step(action.numpy())
        log_probs.append(dist.log_prob(action))
        rewards.append(torch.from_numpy(reward).float() * 1000)  # errors are ~1e-2
    returns = torch.stack(rewards).flip(0).cumsum(0).flip(0)  # reward-to-go, (T-1, batch)
    advantage = returns - returns.mean(1, keepdim=True)
    loss = -(torch.stack(log_probs) * advantage).mean()
    opt.zero_grad()
    loss.backward()
    opt.step()
    if it % 10 == 0 or it == 1:
        print(f"iteration {it:4d}: error after glimpse 1 {1000 * first:.3f}, after "
              f"{args.glimpses} {1000 * info['error'].mean():.3f} (x 1e-3)")
