"""Scaling and PCA for lists of ``(T_i, d)`` frame sequences, fitted on the training episodes only.

scikit-learn's ``StandardScaler`` and ``PCA`` take one matrix; temporal predictors see one per
episode. These wrap them: ``fit`` pools the frames of the training sequences, ``transform`` maps
each sequence, so nothing of a held-out episode ever reaches the fitted statistics.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin, clone
from sklearn.decomposition import PCA
from sklearn.preprocessing import StandardScaler


class SequenceScaler(TransformerMixin, BaseEstimator):
    """Zero mean, unit variance per feature, over the pooled training frames."""

    def fit(self, X, y=None):
        self.model_ = StandardScaler().fit(np.concatenate(X))
        return self

    def transform(self, X):
        # The fitted scaler's arithmetic, without scikit-learn's per-call validation of every sequence.
        mean, scale = self.model_.mean_, self.model_.scale_
        return [(s - mean) / scale for s in X]


class SequencePCA(TransformerMixin, BaseEstimator):
    """PCA keeping ``n_components`` (a variance fraction such as 0.95, or a count), pooled frames.

    ``groups`` splits the columns into blocks that get their own PCA (the thesis reduces moments
    and joints separately): a list of column-index lists, or None for one PCA over all columns.
    """

    def __init__(self, n_components=0.95, groups=None):
        self.n_components = n_components
        self.groups = groups

    def fit(self, X, y=None):
        frames = np.concatenate(X)
        groups = self.groups or [list(range(frames.shape[1]))]
        self.models_ = [clone(PCA(n_components=self.n_components, svd_solver="full")).fit(frames[:, g]) for g in groups]
        self.groups_ = groups
        return self

    def transform(self, X):
        # PCA.transform without its per-call validation: centre, then project (no whitening).
        blocks = [(g, m.mean_, m.components_.T) for m, g in zip(self.models_, self.groups_)]
        return [np.concatenate([(s[:, g] - mean) @ comp for g, mean, comp in blocks], axis=1) for s in X]
