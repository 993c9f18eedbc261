"""Beyond the thesis: a small GRU over the tactile-moment and joint sequence, in torch, CPU-trainable.

The same inputs as the two-HMM classifier (raw moments of every pad and the joint angles, each
frame, standardised on the training frames), read by a one-layer GRU whose last hidden state
feeds a logistic output; trained with Adam on the binary cross-entropy for a fixed number of
epochs. It shows on the leaderboard whether the 2012 methods still hold against a learned
sequence model.

Examples
--------
>>> from baselines.neural import GRUStability
>>> GRUStability().get_params()["hidden"]
32
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.validation import check_is_fitted

from graspbench import PredictorCard
from graspbench.features import MomentFeatures, SequenceScaler


def _batch(seqs, torch):
    lengths = torch.tensor([len(s) for s in seqs])
    padded = torch.nn.utils.rnn.pad_sequence([torch.as_tensor(s, dtype=torch.float32) for s in seqs], batch_first=True)
    return torch.nn.utils.rnn.pack_padded_sequence(padded, lengths, batch_first=True, enforce_sorted=False)


class GRUStability(ClassifierMixin, BaseEstimator):
    card = PredictorCard(
        name="gru",
        kind="baseline",
        version="1.0",
        modalities=("tactile", "joints", "sequence"),
        authors=("graspbench developers",),
        license="Apache-2.0",
        reference="not in the thesis: a neural sequence baseline",
        description="One-layer GRU (32 units) over standardised tactile-moment and joint sequences, Adam, BCE.",
        capabilities=("modalities",),
        # Measured on 2 cores: 1-8 s per fit; one repeat of any protocol by default.
        budget={"*": 1},
    )

    def __init__(self, hidden=32, epochs=40, lr=3e-3, weight_decay=1e-4, batch_size=32, random_state=0):
        self.hidden = hidden
        self.epochs = epochs
        self.lr = lr
        self.weight_decay = weight_decay
        self.batch_size = batch_size
        self.random_state = random_state

    def modalities(self) -> set[str]:
        return {"tactile", "joints", "sequence"}

    def _sequences(self, X):
        return MomentFeatures(representation="raw", joints=True, frames="sequence").transform(X)

    def fit(self, X, y):
        import torch

        y = np.asarray(y)
        self.classes_ = np.unique(y)
        if len(self.classes_) != 2:
            raise ValueError(f"GRUStability is a two-class model; got classes {self.classes_.tolist()}")
        target = torch.as_tensor((y == self.classes_[1]).astype(np.float32))
        self.scaler_ = SequenceScaler().fit(self._sequences(X))
        seqs = self.scaler_.transform(self._sequences(X))
        gen = torch.Generator().manual_seed(self.random_state)
        torch.manual_seed(self.random_state)
        from baselines._gru_net import GRUNet

        self.net_ = GRUNet(seqs[0].shape[1], self.hidden)
        opt = torch.optim.Adam(self.net_.parameters(), lr=self.lr, weight_decay=self.weight_decay)
        loss_fn = torch.nn.BCEWithLogitsLoss()
        self.net_.train()
        for _ in range(self.epochs):
            order = torch.randperm(len(seqs), generator=gen).tolist()
            for start in range(0, len(order), self.batch_size):
                idx = order[start : start + self.batch_size]
                opt.zero_grad()
                loss = loss_fn(self.net_(_batch([seqs[i] for i in idx], torch)), target[idx])
                loss.backward()
                opt.step()
        self.net_.eval()
        return self

    def predict_proba(self, X):
        import torch

        check_is_fitted(self, "net_")
        seqs = self.scaler_.transform(self._sequences(X))
        with torch.no_grad():
            p = torch.sigmoid(self.net_(_batch(seqs, torch))).double().numpy()
        return np.column_stack([1 - p, p])

    def predict(self, X):
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]
