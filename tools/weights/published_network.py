"""The published look-around network (srama2512/sidekicks misc/models.py; its decoder as
visual-exploration's look-around/policy.py, whose base/base_policy.py adds BatchNorms:
VisualExplorationNetwork below) for any view size the library builds, with the
switches whose variants lookaround maps: ACT and critic with or without the time input, the LSTM
named `aggregate` or `lstm`, the decoder on the L1-normalised h or on h. Module names and state_dict
layout are the published ones; the view size only changes how many conv / up-conv stages exist."""
import torch
import torch.nn as nn
import torch.nn.functional as F


class PublishedNetwork(nn.Module):
    def __init__(self, N, M, C, A, H=32, time_input=True, lstm_name="aggregate", normalize=True):
        super().__init__()
        self.N, self.M, self.C, self.H = N, M, C, H
        self.time_input, self.lstm_name, self.normalize = time_input, lstm_name, normalize
        pools = {8: 1, 16: 2, 32: 3, 64: 4}[H]
        ch = lambda s: 64 if s == pools - 1 else 32
        layers = [nn.Conv2d(C, ch(0), 5, 1, 2), nn.MaxPool2d(3, 2), nn.ReLU()]
        for s in range(1, pools):
            layers += [nn.Conv2d(ch(s - 1), ch(s), 5, 1, 2), nn.ReLU(), nn.AvgPool2d(3, 2)]
        layers += [nn.Flatten(), nn.Linear(576, 256), nn.ReLU()]
        self.sense_im = nn.Sequential(*layers)
        self.sense_pro = nn.Sequential(nn.Linear(3, 16), nn.ReLU())
        self.fuse = nn.Sequential(nn.Linear(272, 256), nn.ReLU(), nn.Linear(256, 256),
                                  nn.BatchNorm1d(256))
        setattr(self, lstm_name, nn.LSTM(256, 256, 1))
        inputs = 260 if time_input else 259

        def head(out):
            return nn.Sequential(nn.Linear(inputs, 128), nn.ReLU(), nn.Linear(128, 128), nn.ReLU(),
                                 nn.BatchNorm1d(128), nn.Linear(128, out))
        self.act = head(A)
        self.critic = head(1)
        up_in = lambda k: 64 if k == 0 else (256 if k == 1 else 128)
        up_out = lambda k: N * M * C if k == pools - 1 else up_in(k + 1)
        dec = [nn.BatchNorm1d(256), nn.Linear(256, 1024), nn.LeakyReLU(0.2), nn.Unflatten(1, (64, 4, 4))]
        for k in range(pools):
            dec += [nn.ConvTranspose2d(up_in(k), up_out(k), 5, 2, 2, 1),
                    nn.LeakyReLU(0.8 if k == pools - 1 else 0.2)]
        self.decode = nn.Sequential(*dec)

    def forward(self, im, pro, t, hidden):
        x = self.fuse(torch.cat([self.sense_im(im), self.sense_pro(pro)], dim=1))
        _, hidden = getattr(self, self.lstm_name)(x.unsqueeze(0), hidden)
        h = hidden[0][0]
        parts = [h, pro] + ([torch.full((h.size(0), 1), float(t))] if self.time_input else [])
        act_in = torch.cat(parts, dim=1)
        probs = F.softmax(self.act(act_in), dim=1)
        value = self.critic(act_in)
        decoded = self.decode(F.normalize(h, p=1, dim=1) if self.normalize else h)
        return probs, value, decoded.reshape(h.size(0), -1), hidden


class VisualExplorationNetwork(PublishedNetwork):
    """The network of srama2512/visual-exploration (the Science Robotics code: base/base_policy.py),
    which differs from sidekicks' misc/models.py (PublishedNetwork, lookaround's layout) by a
    BatchNorm after FUSE's first Linear and after each hidden Linear of ACT and the critic, before
    the ReLU: fuse.{0 Linear, 1 BN, 3 Linear, 4 BN}, act.{0 Linear, 1 BN, 3 Linear, 4 BN, 6
    Linear}. In evaluation each such BatchNorm is an affine map that folds into its Linear
    (convert_published.py does), giving the PublishedNetwork layout."""
    def __init__(self, N, M, C, A, H=32):
        super().__init__(N, M, C, A, H)
        self.fuse = nn.Sequential(nn.Linear(272, 256), nn.BatchNorm1d(256), nn.ReLU(),
                                  nn.Linear(256, 256), nn.BatchNorm1d(256))

        def head(out):
            return nn.Sequential(nn.Linear(260, 128), nn.BatchNorm1d(128), nn.ReLU(),
                                 nn.Linear(128, 128), nn.BatchNorm1d(128), nn.ReLU(),
                                 nn.Linear(128, out))
        self.act = head(A)
        self.critic = head(1)


def from_state_dict_shapes(sd, normalize=True):
    """A PublishedNetwork whose geometry and variants match a state_dict's names and shapes."""
    C = sd["sense_im.0.weight"].shape[1]
    convs = sum(1 for k in sd if k.startswith("sense_im.") and k.endswith(".weight") and sd[k].dim() == 4)
    H = 4 << convs
    ups = sum(1 for k in sd if k.startswith("decode.") and k.endswith(".weight") and sd[k].dim() == 4)
    maps = sd["decode.%d.weight" % (2 + 2 * ups)].shape[1]
    A = sd["act.5.weight"].shape[0]
    lstm = "lstm" if "lstm.weight_ih_l0" in sd else "aggregate"
    time_input = sd["act.0.weight"].shape[1] == 260
    # N and M only enter through N*M*C; any split works for the state_dict.
    return PublishedNetwork(1, maps // C, C, A, H, time_input, lstm, normalize)


def episode_inputs(B, C, H, T, seed=7):
    """A fixed episode: images in [-0.5, 0.5), proprioception (d_elev, d_azim, elev)."""
    gen = torch.Generator().manual_seed(seed)
    out = []
    for t in range(T):
        im = torch.rand(B, C, H, H, generator=gen) - 0.5
        pro = torch.tensor([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]) if t == 0 else \
            torch.tensor([[1.0, -2.0, float(min(t, 1))], [-1.0, 1.0, float(max(1 - t, 0))]])
        out.append((im, pro[:B]))
    return out


def run_episode(net, inputs):
    net.eval()
    B = inputs[0][0].shape[0]
    hidden = (torch.zeros(1, B, 256), torch.zeros(1, B, 256))
    results = []
    with torch.no_grad():
        for t, (im, pro) in enumerate(inputs):
            probs, value, pred, hidden = net(im, pro, t, hidden)
            results.append((probs, value, pred))
    return results
