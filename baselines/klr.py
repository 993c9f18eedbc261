"""Kernel logistic regression on touch and pose (thesis chapter 4, eq. 4.2-4.7).

Written here because no maintained library offers KLR: scikit-learn's ``LogisticRegression`` is
linear, and kernelising it through ``Nystroem`` is an approximation, used here only past a size
threshold. The model is

    P(stable | x) = 1 / (1 + exp(-sum_i v_i K(x, x_i)))                       (4.2)

with v minimising  -sum_i log P(S_i | x_i; v) + c v'Kv                        (4.3)

by Newton's method. The kernel is the product K = K_t(tactile) K_g(pose) K_a(angle) (4.4):
isotropic Gaussians on the normalised central tactile moments (sigma_t), on the object-relative
hand position (sigma_p) and on the approach angle to gravity (sigma_a), and the antipodal
von Mises-Fisher pair cosh(sigma_o o1.o2) on the orientation quaternions (4.6), scaled by
cosh(sigma_o) so that K(x, x) = 1 (the Gaussians' normalising constants are absorbed into c).
``variant`` selects K_t alone, K_g K_a alone, or the product.

Above ``nystroem_threshold`` training grasps the Gram matrix is replaced by a Nystroem
approximation on ``n_landmarks`` landmarks (phi = K_nm K_mm^-1/2) and the same objective is solved
in the primal (||w||^2 = v'Kv): fit cost grows linearly in n instead of cubically. The Newton
solves run in numpy by default, or in torch (``backend="torch"``); ``benchmarks/predict_latency.py``
measures which is faster on the machine at hand.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.spatial.distance import cdist
from scipy.special import expit
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.preprocessing import StandardScaler
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from graspbench import PredictorCard
from graspbench.features import MomentFeatures, PoseFeatures

# Column layout of the feature matrix KLRStability builds: tactile block, then pose (3 + 4 + 1).
POSE_WIDTH = 8


def kernel_distances(A: np.ndarray, B: np.ndarray, *, n_tactile: int, variant: str) -> dict[str, np.ndarray]:
    """The squared distances eq. 4.4's factors are built from, each pair computed on its own (``cdist``).

    A sub-matrix therefore equals the matrix of the subset exactly, which lets a grid search build
    them once per fold and share them across bandwidths and regularisation values.
    """
    if variant not in ("tactile", "pose", "tactile+pose"):
        raise ValueError(f"variant {variant!r}: expected 'tactile', 'pose' or 'tactile+pose'")
    d = {}
    if variant != "pose":
        d["tactile"] = cdist(A[:, :n_tactile], B[:, :n_tactile], "sqeuclidean")
    if variant != "tactile":
        p0 = n_tactile
        d["position"] = cdist(A[:, p0 : p0 + 3], B[:, p0 : p0 + 3], "sqeuclidean")
        # |q1.q2| for unit quaternions from ||q1 - q2||^2 = 2 - 2 q1.q2.
        d["quaternion"] = np.abs(1 - cdist(A[:, p0 + 3 : p0 + 7], B[:, p0 + 3 : p0 + 7], "sqeuclidean") / 2)
        d["angle"] = cdist(A[:, p0 + 7 : p0 + 8], B[:, p0 + 7 : p0 + 8], "sqeuclidean")
    return d


def kernel_from_distances(
    d: dict[str, np.ndarray], *, sigma_t: float, sigma_p: float, sigma_o: float, sigma_a: float
) -> np.ndarray:
    """K of eq. 4.4 from :func:`kernel_distances`: Gaussians, and the antipodal vMF pair on quaternions."""
    K = None
    for name, sigma in (("tactile", sigma_t), ("position", sigma_p), ("angle", sigma_a)):
        if name in d:
            factor = np.exp(-d[name] / (2 * sigma**2))
            K = factor if K is None else K * factor
    if "quaternion" in d:
        dots = d["quaternion"]
        K *= np.exp(sigma_o * (dots - 1)) * (1 + np.exp(-2 * sigma_o * dots)) / (1 + np.exp(-2 * sigma_o))
    return K


def product_kernel(
    A: np.ndarray,
    B: np.ndarray,
    *,
    n_tactile: int,
    variant: str,
    sigma_t: float,
    sigma_p: float,
    sigma_o: float,
    sigma_a: float,
) -> np.ndarray:
    """K(A, B) of eq. 4.4 for feature rows laid out as [tactile | position(3) | quaternion(4) | angle(1)]."""
    return kernel_from_distances(
        kernel_distances(A, B, n_tactile=n_tactile, variant=variant),
        sigma_t=sigma_t,
        sigma_p=sigma_p,
        sigma_o=sigma_o,
        sigma_a=sigma_a,
    )


class _Ops:
    """The handful of array operations the Newton solvers need, in numpy or torch (float64)."""

    def __init__(self, backend: str):
        if backend not in ("numpy", "torch"):
            raise ValueError(f"backend {backend!r}: expected 'numpy' or 'torch'")
        self.torch = backend == "torch"
        if self.torch:
            import torch

            self.t = torch

    def array(self, a):
        return self.t.as_tensor(a, dtype=self.t.float64) if self.torch else np.asarray(a, float)

    def zeros(self, n):
        return self.t.zeros(n, dtype=self.t.float64) if self.torch else np.zeros(n)

    def eye(self, n):
        return self.t.eye(n, dtype=self.t.float64) if self.torch else np.eye(n)

    def sigmoid(self, x):
        return self.t.sigmoid(x) if self.torch else expit(x)

    def solve(self, A, b):
        return self.t.linalg.solve(A, b) if self.torch else np.linalg.solve(A, b)

    def spd_solve(self, A, b):
        """A^-1 b for symmetric positive definite A, by Cholesky (half the work of LU)."""
        if self.torch:
            return self.t.cholesky_solve(b[:, None], self.t.linalg.cholesky(A))[:, 0]
        return cho_solve(cho_factor(A, lower=True, check_finite=False), b, check_finite=False)

    def outer(self, a, b):
        return self.t.outer(a, b) if self.torch else np.outer(a, b)

    def sqrt(self, x):
        return self.t.sqrt(x) if self.torch else np.sqrt(x)

    def softplus_sum(self, f):
        return float(self.t.nn.functional.softplus(f).sum()) if self.torch else float(np.logaddexp(0, f).sum())

    def absmax(self, x):
        return float(x.abs().max()) if self.torch else float(np.abs(x).max())

    def numpy(self, x):
        return x.numpy() if self.torch else x


def klr_objective(v: np.ndarray, K: np.ndarray, y: np.ndarray, c: float, ops: _Ops | None = None) -> float:
    """Eq. 4.3: negative log-likelihood plus c v'Kv (labels y in {0, 1})."""
    ops = ops or _Ops("numpy")
    f = K @ v
    return ops.softplus_sum(f) - float(y @ f) + c * float(v @ f)


def newton_klr(
    K: np.ndarray,
    y: np.ndarray,
    c: float,
    *,
    backend: str = "numpy",
    tol: float = 1e-10,
    max_iter: int = 100,
    v0: np.ndarray | None = None,
) -> np.ndarray:
    """Minimise eq. 4.3 over v by damped Newton steps.

    The Newton step solves (W K + 2c I) dv = p - y + 2c v with W = diag(p(1-p)). With S = W^1/2 the
    push-through identity gives dv = (r - S M^-1 S K r) / 2c, M = 2c I + S K S: M is symmetric
    positive definite (eigenvalues >= 2c), so a Cholesky solve replaces LU and no W^-1 appears.
    ``v0`` starts from another solution (a neighbouring c on a regularisation path) instead of 0;
    the optimum is the same, reached in fewer steps.
    """
    ops = _Ops(backend)
    K, y = ops.array(K), ops.array(y)
    n = len(y)
    diagonal = ops.eye(n) > 0
    v = ops.zeros(n) if v0 is None else ops.array(v0)
    obj = klr_objective(v, K, y, c, ops)
    for _ in range(max_iter):
        p = ops.sigmoid(K @ v)
        s = ops.sqrt(p * (1 - p))
        r = p - y + 2 * c * v
        M = K * ops.outer(s, s)
        M[diagonal] += 2 * c
        step = (r - s * ops.spd_solve(M, s * (K @ r))) / (2 * c)
        t = 1.0
        while True:  # backtracking keeps every step a descent step
            new = v - t * step
            new_obj = klr_objective(new, K, y, c, ops)
            if new_obj <= obj + 1e-12 or t < 1e-8:
                break
            t /= 2
        v, done = new, abs(obj - new_obj) <= tol * max(1.0, abs(obj))
        obj = new_obj
        if done:
            break
    return ops.numpy(v)


def newton_primal(
    Phi: np.ndarray, y: np.ndarray, c: float, *, backend: str = "numpy", tol: float = 1e-10, max_iter: int = 100
) -> np.ndarray:
    """Minimise -loglik(Phi w) + c ||w||^2 by Newton's method (the Nystroem form of eq. 4.3)."""
    ops = _Ops(backend)
    Phi, y = ops.array(Phi), ops.array(y)
    m = Phi.shape[1]
    eye = ops.eye(m)
    w = ops.zeros(m)
    for _ in range(max_iter):
        p = ops.sigmoid(Phi @ w)
        grad = Phi.T @ (p - y) + 2 * c * w
        step = ops.solve((Phi * (p * (1 - p))[:, None]).T @ Phi + 2 * c * eye, grad)
        w = w - step
        if ops.absmax(step) < tol:
            break
    return ops.numpy(w)


class KernelLogisticRegression(ClassifierMixin, BaseEstimator):
    """KLR on array input with the product kernel of eq. 4.4 (see the module docstring)."""

    def __init__(
        self,
        variant="tactile+pose",
        n_tactile=30,
        c=0.01,
        sigma_t=1.0,
        sigma_p=0.02,
        sigma_o=10.0,
        sigma_a=0.3,
        nystroem_threshold=2000,
        n_landmarks=500,
        backend="numpy",
        random_state=0,
    ):
        self.variant = variant
        self.n_tactile = n_tactile
        self.c = c
        self.sigma_t = sigma_t
        self.sigma_p = sigma_p
        self.sigma_o = sigma_o
        self.sigma_a = sigma_a
        self.nystroem_threshold = nystroem_threshold
        self.n_landmarks = n_landmarks
        self.backend = backend
        self.random_state = random_state

    def _kernel(self, A, B):
        return product_kernel(
            A,
            B,
            n_tactile=self.n_tactile,
            variant=self.variant,
            sigma_t=self.sigma_t,
            sigma_p=self.sigma_p,
            sigma_o=self.sigma_o,
            sigma_a=self.sigma_a,
        )

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.classifier_tags.multi_class = False  # eq. 4.2 is a two-class model
        return tags

    def fit(self, X, y):
        X, y = validate_data(self, X, y, dtype=float)
        check_classification_targets(y)
        self.classes_, y01 = np.unique(y, return_inverse=True)
        if len(self.classes_) != 2:
            raise ValueError(
                f"Only binary classification is supported. KLR (eq. 4.2) got {len(self.classes_)} "
                f"class(es): {self.classes_.tolist()}"
            )
        y01 = y01.astype(float)
        _Ops(self.backend)  # refuse an unknown backend before any work
        if len(X) <= self.nystroem_threshold:
            self.X_ = X
            self.v_ = newton_klr(self._kernel(X, X), y01, self.c, backend=self.backend)
            self.landmarks_ = None
        else:
            rng = np.random.default_rng(self.random_state)
            self.landmarks_ = X[rng.choice(len(X), size=min(self.n_landmarks, len(X)), replace=False)]
            evals, evecs = np.linalg.eigh(self._kernel(self.landmarks_, self.landmarks_))
            keep = evals > 1e-10 * evals.max()
            self.projection_ = evecs[:, keep] / np.sqrt(evals[keep])  # K_mm^-1/2 on its range
            self.w_ = newton_primal(
                self._kernel(X, self.landmarks_) @ self.projection_, y01, self.c, backend=self.backend
            )
        return self

    def decision_function(self, X):
        check_is_fitted(self, "classes_")
        return self._decision(validate_data(self, X, dtype=float, reset=False))

    def _decision(self, X: np.ndarray) -> np.ndarray:
        """The decision on an already validated float array (KLRStability builds its own)."""
        if self.landmarks_ is None:
            return self._kernel(X, self.X_) @ self.v_
        return self._kernel(X, self.landmarks_) @ self.projection_ @ self.w_

    def predict_proba(self, X):
        return self._proba(self.decision_function(X))

    @staticmethod
    def _proba(decision: np.ndarray) -> np.ndarray:
        p = expit(decision)
        return np.column_stack([1 - p, p])

    def predict(self, X):
        check_is_fitted(self, "classes_")
        return self.classes_[(self.decision_function(X) > 0).astype(int)]


class _TouchPose:
    """Episodes -> [normalised central moments (30) | object-relative pose (7) | angle (1)]."""

    def __init__(self, variant):
        self.variant = variant

    def matrix(self, X) -> np.ndarray:
        parts = []
        if self.variant in ("tactile", "tactile+pose"):
            parts.append(MomentFeatures(representation="central", joints=False).transform(X))
        else:
            parts.append(np.zeros((len(X), 0)))
        if self.variant in ("pose", "tactile+pose"):
            parts.append(PoseFeatures().transform(X))
        else:
            parts.append(np.zeros((len(X), POSE_WIDTH)))
        return np.concatenate(parts, axis=1)


class KLRStability(ClassifierMixin, BaseEstimator):
    """Thesis chapter 4's predictor on episodes: touch, pose, or both.

    ``param_grid`` (searched by the harness's inner loop) is the regularisation c with the tactile
    bandwidth sigma_t, or with the angle bandwidth sigma_a for the pose-only variant; sigma_p and
    sigma_o are fixed parameters, as in the thesis. Tactile moments are standardised on the
    training episodes.
    """

    card = PredictorCard(
        name="klr",
        kind="baseline",
        version="1.1",
        modalities=("tactile", "pose"),
        authors=("graspbench developers",),
        license="Apache-2.0",
        reference="Bekiroglu 2012, chapter 4 (eq. 4.2-4.7)",
        description="Kernel logistic regression, product kernel on central tactile moments, object-relative pose "
        "and approach angle; Newton fit, Nystroem past a size threshold.",
        capabilities=("modalities", "search_predict"),
        options={"variant": ("tactile", "pose", "tactile+pose")},
    )

    # Bandwidths: sigma_t ~ sqrt(30) for 30 standardised moments (so typical pairs are not all ~0),
    # 5 cm for positions, sigma_o = 4 for quaternions (cosh(4 d)/cosh 4 halves by d = 0.83), 0.5 rad.
    def __init__(
        self,
        variant="tactile+pose",
        c=0.01,
        sigma_t=5.0,
        sigma_p=0.05,
        sigma_o=4.0,
        sigma_a=0.5,
        nystroem_threshold=2000,
        n_landmarks=500,
        random_state=0,
    ):
        self.variant = variant
        self.c = c
        self.sigma_t = sigma_t
        self.sigma_p = sigma_p
        self.sigma_o = sigma_o
        self.sigma_a = sigma_a
        self.nystroem_threshold = nystroem_threshold
        self.n_landmarks = n_landmarks
        self.random_state = random_state

    @property
    def param_grid(self) -> dict:
        bandwidth = (
            ("sigma_a", [0.1, 0.2, 0.5, 1.0, 2.0])
            if self.variant == "pose"
            else ("sigma_t", [1.25, 2.5, 5.0, 10.0, 20.0])
        )
        return {"c": [0.001, 0.003, 0.01, 0.03, 0.1], bandwidth[0]: bandwidth[1]}

    def modalities(self) -> set[str]:
        return {"tactile+pose": {"tactile", "pose"}, "tactile": {"tactile"}, "pose": {"pose"}}[self.variant]

    def _model(self, n_tactile, **params):
        kw = dict(
            variant=self.variant,
            n_tactile=n_tactile,
            c=self.c,
            sigma_t=self.sigma_t,
            sigma_p=self.sigma_p,
            sigma_o=self.sigma_o,
            sigma_a=self.sigma_a,
            nystroem_threshold=self.nystroem_threshold,
            n_landmarks=self.n_landmarks,
            random_state=self.random_state,
        )
        return KernelLogisticRegression(**{**kw, **params})

    def fit(self, X, y):
        M = _TouchPose(self.variant).matrix(X)
        n_tactile = M.shape[1] - POSE_WIDTH
        self.scaler_ = StandardScaler().fit(M[:, :n_tactile]) if n_tactile else None
        self.model_ = self._model(n_tactile).fit(self._scaled(M), np.asarray(y))
        self.classes_ = self.model_.classes_
        return self

    def _scaled(self, M, scaler=None):
        n_tactile = M.shape[1] - POSE_WIDTH
        if not n_tactile:  # the pose variant: nothing to standardise (and no fitted scaler to ask)
            return M
        scaler = scaler or self.scaler_
        # The fitted scaler's own arithmetic, without its per-call validation (a third of the latency).
        tactile = (M[:, :n_tactile] - scaler.mean_) / scaler.scale_
        return np.concatenate([tactile, M[:, n_tactile:]], axis=1)

    def predict_proba(self, X):
        check_is_fitted(self, "model_")
        return self.model_._proba(self.model_._decision(self._scaled(_TouchPose(self.variant).matrix(X))))

    def predict(self, X):
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]

    def search_predict(self, X, y, folds, grid, method):
        """Out-of-fold predictions for every grid point (see :mod:`graspbench.harness.search`).

        Per inner fold the features are standardised once and the kernel's distance matrices
        computed once; each (bandwidth) Gram matrix is built once and shared by every c, and the
        Newton fits run down the regularisation path, each warm-started from the last. The optimum
        of eq. 4.3 is unique (strictly convex), so this is ``fit``'s solution to Newton's tolerance:
        the same labels, P(stable) within about 1e-8 (tests hold it to 1e-6).
        """
        y = np.asarray(y)
        M = _TouchPose(self.variant).matrix(X)
        n_tactile = M.shape[1] - POSE_WIDTH
        out = np.full((len(grid), len(X)), np.nan)
        for train, test in folds:
            if len(train) > self.nystroem_threshold:  # the Nystroem form has no shared Gram matrix: fit each point
                for i, g in enumerate(grid):
                    model = clone(self).set_params(**g).fit(X[train], y[train])
                    out[i, test] = predict_column(model, X[test], method)
                continue
            scaler = StandardScaler().fit(M[train, :n_tactile]) if n_tactile else None
            Zt, Zs = self._scaled(M[train], scaler), self._scaled(M[test], scaler)
            d_tt = kernel_distances(Zt, Zt, n_tactile=n_tactile, variant=self.variant)
            d_st = kernel_distances(Zs, Zt, n_tactile=n_tactile, variant=self.variant)
            classes, y01 = np.unique(y[train], return_inverse=True)
            by_bandwidth: dict = {}
            for i, g in enumerate(grid):
                key = tuple(sorted((k, v) for k, v in g.items() if k != "c"))
                by_bandwidth.setdefault(key, []).append(i)
            for members in by_bandwidth.values():
                first = self._model(n_tactile, **grid[members[0]])
                sig = dict(sigma_t=first.sigma_t, sigma_p=first.sigma_p, sigma_o=first.sigma_o, sigma_a=first.sigma_a)
                K_tt, K_st = kernel_from_distances(d_tt, **sig), kernel_from_distances(d_st, **sig)
                v = None
                # Strongest regularisation first, each fit warm-started from the previous one's optimum.
                for i in sorted(members, key=lambda i: -self._model(n_tactile, **grid[i]).c):
                    model = self._model(n_tactile, **grid[i])
                    v = newton_klr(K_tt, y01.astype(float), model.c, backend=model.backend, v0=v)
                    proba = model._proba(K_st @ v)
                    out[i, test] = classes[np.argmax(proba, axis=1)] if method == "predict" else proba[:, 1]
        return out


def predict_column(model, X, method):
    if method == "predict":
        return model.predict(X)
    return model.predict_proba(X)[:, list(model.classes_).index(1)]
