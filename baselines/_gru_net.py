"""The torch module of :mod:`baselines.neural`, apart so that importing baselines does not import torch."""

from __future__ import annotations

import torch


class GRUNet(torch.nn.Module):
    def __init__(self, n_in: int, hidden: int):
        super().__init__()
        self.gru = torch.nn.GRU(n_in, hidden, batch_first=True)
        self.out = torch.nn.Linear(hidden, 1)

    def forward(self, packed):
        _, h = self.gru(packed)
        return self.out(h[-1]).squeeze(-1)
