"""The Bayesian network of thesis chapter 5 over table 5.1's variables, with partial-observation inference.

Every continuous variable is discretised in two steps (5.1): ``KernelPCA`` to at most
``n_components`` dimensions, then a ``GaussianMixture`` of ``n_states`` components whose most
likely component is the state (one-dimensional variables skip the projection); the object class
is discrete already. Both steps are fitted in :meth:`BayesNetStability.fit`, on training episodes
only. The structure over the stability node ``S`` and the variables is a maximum-weight spanning
tree (Chow-Liu, pgmpy's ``TreeSearch``) refined by greedy hill climbing on BIC (pgmpy's
``causal_discovery.HillClimbSearch`` started from that tree, as the thesis does after Leray and
Francois); the conditional tables are BDeu posterior means (pgmpy's ``DiscreteBayesianEstimator``),
and queries are exact variable elimination (pgmpy's ``VariableElimination``; the thesis used the
junction tree, which gives the same exact posteriors).

One fitted network answers P(S | O, A, H) (:meth:`predict_proba`) and P(S | O, A1-A3)
(:meth:`predict_proba_partial`, the variables known before execution: the rest are marginalised),
and any class-conditional query such as P(npos | S, obcl) (:meth:`query`). The number of states
is chosen by the harness's inner loop (``param_grid``), as the thesis chose it by cross-validated
classification. ``select=True`` runs the thesis' HITON-style variable selection
(:func:`select_variables`) inside ``fit``, on the training episodes only; by default the variable
set is the parameter as given, variables every graspbench dataset has (the 3-D tactile variables
pG, pC and aNV need the hand's URDF and can be asked for by name).

Examples
--------
>>> from baselines.bayesnet import BayesNetStability
>>> BayesNetStability().get_params()["n_states"]
5
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.decomposition import KernelPCA
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import GaussianMixture
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils.validation import check_is_fitted

from graspbench import PredictorCard
from graspbench.features.grasp_variables import VARIABLES, grasp_variables

THESIS = "Bekiroglu, Learning to Assess Grasp Stability from Vision, Touch and Proprioception, KTH 2012, ch. 5"
TARGET = "S"


class BayesNetStability(ClassifierMixin, BaseEstimator):
    card = PredictorCard(
        name="bn",
        kind="baseline",
        version="1.0",
        modalities=("object", "pose", "joints", "tactile"),
        authors=("graspbench developers",),
        license="Apache-2.0",
        reference=THESIS,
        description="Discrete Bayesian network (Chow-Liu + BIC hill climbing, pgmpy) over table 5.1's variables, "
        "discretised by KernelPCA + GaussianMixture; answers full and partial observation.",
        capabilities=("modalities", "predict_proba_partial"),
    )
    param_grid = {"n_states": [3, 5, 8]}

    def __init__(
        self,
        variables=("obcl", "npos", "rad", "fcon", "iC"),
        n_states=5,
        n_components=3,
        max_indegree=3,
        equivalent_sample_size=5.0,
        select=False,
        random_state=0,
    ):
        self.variables = variables
        self.n_states = n_states
        self.n_components = n_components
        self.max_indegree = max_indegree
        self.equivalent_sample_size = equivalent_sample_size
        self.select = select
        self.random_state = random_state

    def modalities(self) -> set[str]:
        return set().union(*(VARIABLES[v].modalities for v in self.variables))

    # --- fitting ---------------------------------------------------------------------------------
    def fit(self, X, y):
        y = np.asarray(y).astype(int)
        self.classes_ = np.unique(y)
        if len(self.classes_) != 2:
            raise ValueError(f"BayesNetStability needs two classes, got {list(self.classes_)}")
        self.variables_ = tuple(select_variables(self, X, y) if self.select else self.variables)
        values = grasp_variables(X, list(self.variables_))
        self.discretisers_ = {}
        states = {TARGET: y}
        for name, block in values.items():
            self.discretisers_[name] = _Discretiser(
                VARIABLES[name].categorical, self.n_states, self.n_components, self.random_state
            ).fit(block)
            states[name] = self.discretisers_[name].transform(block)
        self.network_ = learn_network(
            pd.DataFrame(states),
            self._state_names(),
            max_indegree=self.max_indegree,
            equivalent_sample_size=self.equivalent_sample_size,
        )
        return self

    def _state_names(self) -> dict[str, list[int]]:
        names = {TARGET: [int(c) for c in self.classes_]}
        names.update({v: list(range(d.n_states_)) for v, d in self.discretisers_.items()})
        return names

    # --- inference -------------------------------------------------------------------------------
    def predict_proba(self, X):
        """P(S | every variable) per episode, columns in ``classes_`` order."""
        return self._posterior(X, list(self.variables_))

    def predict_proba_partial(self, X):
        """P(S | the variables known before execution): object and planned action, no touch, no fcon."""
        return self._posterior(X, [v for v in self.variables_ if VARIABLES[v].before_execution])

    def predict(self, X):
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]

    def evidence(self, X, observed) -> list[dict[str, int]]:
        """Each episode's discretised states of ``observed`` (an unseen object class is left unobserved)."""
        check_is_fitted(self, "network_")
        values = grasp_variables(X, list(observed))
        columns = {name: self.discretisers_[name].transform(block) for name, block in values.items()}
        return [{name: int(col[i]) for name, col in columns.items() if col[i] >= 0} for i in range(len(X))]

    def query(self, variables, evidence: dict | None = None):
        """Any exact query of the fitted network, e.g. ``query(["npos"], {"S": 1, "obcl": 0})`` (pgmpy factor)."""
        check_is_fitted(self, "network_")
        return self.network_.inference.query(list(variables), evidence=evidence or None, show_progress=False)

    def _posterior(self, X, observed):
        check_is_fitted(self, "network_")
        out = np.empty((len(X), len(self.classes_)))
        cache: dict[tuple, np.ndarray] = {}
        for i, ev in enumerate(self.evidence(X, observed)):
            key = tuple(sorted(ev.items()))
            if key not in cache:
                cache[key] = self.network_.posterior(ev)
            out[i] = cache[key]
        return out


def select_variables(
    bn: BayesNetStability, X, y, *, keep=("obcl", "npos"), per_group: int = 2, threshold: float = 0.95
) -> list[str]:
    """The thesis' HITON-style selection (5.3.2), on the training episodes it is given.

    The Markov blanket of S in a network learned on all of ``bn.variables`` (plus ``keep``), then
    greedy backward removal scored by 3-fold cross-validated accuracy of an RBF SVM on the
    variables' values; at most ``per_group`` variables per group (O, A, H); it stops once a removal
    would fall below ``threshold`` of the blanket's accuracy and returns the best subset seen.
    """
    from sklearn.base import clone
    from sklearn.model_selection import StratifiedKFold, cross_val_score
    from sklearn.pipeline import make_pipeline
    from sklearn.svm import SVC

    candidates = list(bn.variables)
    keep = [v for v in keep if v in candidates]
    full = clone(bn).set_params(select=False).fit(X, y)
    blanket = set(full.network_.model.get_markov_blanket(TARGET)) | set(keep)
    current = [v for v in candidates if v in blanket]
    values = grasp_variables(X, current)
    cv = StratifiedKFold(3, shuffle=True, random_state=bn.random_state)

    def columns(name):
        block = values[name]
        if VARIABLES[name].categorical:
            return (np.asarray(block)[:, None] == np.unique(block)[None, :]).astype(float)
        return np.asarray(block, float).reshape(len(block), -1)

    def score(names):
        Z = np.concatenate([columns(n) for n in names], axis=1)
        return float(cross_val_score(make_pipeline(StandardScaler(), SVC()), Z, y, cv=cv).mean())

    def capped(names):
        return all(sum(VARIABLES[n].group == g for n in names) <= per_group for g in "OAH")

    base = score(current)
    best = (base, list(current)) if capped(current) else (-np.inf, None)
    while [v for v in current if v not in keep]:
        trials = [(score([u for u in current if u != v]), v) for v in current if v not in keep]
        s, drop = max(trials, key=lambda t: t[0])
        if s < threshold * base and capped(current):
            break
        current.remove(drop)
        if capped(current) and s > best[0]:
            best = (s, list(current))
    return best[1] if best[1] is not None else list(current)


class _Discretiser:
    """Two-step discretisation of one variable: KernelPCA (when multi-dimensional), then a GMM's states."""

    def __init__(self, categorical, n_states, n_components, random_state):
        self.categorical, self.n_states, self.n_components, self.random_state = (
            categorical,
            n_states,
            n_components,
            random_state,
        )

    def fit(self, block):
        if self.categorical:
            self.categories_ = sorted(set(np.asarray(block).tolist()))
            self.n_states_ = len(self.categories_)
            return self
        block = np.asarray(block, float).reshape(len(block), -1)
        steps = [StandardScaler()]
        if block.shape[1] > 1:
            steps.append(
                KernelPCA(
                    n_components=min(self.n_components, block.shape[1]),
                    kernel="rbf",
                    gamma=1.0 / block.shape[1],
                    random_state=self.random_state,
                )
            )
        self.projection_ = make_pipeline(*steps).fit(block)
        z = self.projection_.transform(block)
        k = max(1, min(self.n_states, len(np.unique(z, axis=0))))
        with warnings.catch_warnings():  # an EM that stops at max_iter still gives usable states
            warnings.simplefilter("ignore", ConvergenceWarning)
            self.mixture_ = GaussianMixture(
                k, covariance_type="full", reg_covar=1e-4, random_state=self.random_state
            ).fit(z)
        self.n_states_ = k
        return self

    def transform(self, block) -> np.ndarray:
        if self.categorical:
            index = {c: i for i, c in enumerate(self.categories_)}
            return np.array([index.get(v, -1) for v in np.asarray(block).tolist()])
        z = self.projection_.transform(np.asarray(block, float).reshape(len(block), -1))
        return self.mixture_.predict(z)


class FittedNetwork:
    """A pgmpy ``DiscreteBayesianNetwork`` with its variable-elimination engine and the target's posterior."""

    def __init__(self, model, target: str = TARGET):
        from pgmpy.inference import VariableElimination

        self.model, self.target = model, target
        self.inference = VariableElimination(model)
        self.states = list(model.get_cpds(target).state_names[target])

    @property
    def edges(self) -> list[tuple[str, str]]:
        return sorted(self.model.edges())

    def posterior(self, evidence: dict[str, int]) -> np.ndarray:
        """P(target | evidence) over ``states``; unobserved variables are summed out exactly."""
        evidence = {k: v for k, v in evidence.items() if k in self.model.nodes and k != self.target}
        factor = self.inference.query([self.target], evidence=evidence or None, show_progress=False)
        names = factor.state_names[self.target]
        return np.array([factor.values[names.index(s)] for s in self.states])


def learn_network(
    data: pd.DataFrame,
    state_names: dict[str, list],
    *,
    target: str = TARGET,
    max_indegree: int = 3,
    equivalent_sample_size: float = 5.0,
) -> FittedNetwork:
    """Structure (Chow-Liu tree, then BIC hill climbing from it) and BDeu tables from discrete ``data``."""
    import logging

    from pgmpy.causal_discovery import HillClimbSearch
    from pgmpy.models import DiscreteBayesianNetwork
    from pgmpy.parameter_estimator import DiscreteBayesianEstimator

    with warnings.catch_warnings():  # importing pgmpy 1.1's estimators warns about its own StructureScore move
        warnings.simplefilter("ignore", FutureWarning)
        from pgmpy.estimators import TreeSearch

    logging.getLogger("pgmpy").setLevel(logging.ERROR)  # pgmpy logs every inferred state name at INFO
    data = data.astype(int).astype("category")  # pgmpy reads integer columns as continuous
    if data.shape[1] > 1:
        tree = TreeSearch(data, root_node=target, n_jobs=1).estimate(estimator_type="chow-liu", show_progress=False)
        tree.add_nodes_from(data.columns)  # a variable with no mutual information is left out of the tree
        search = HillClimbSearch(
            scoring_method="bic-d", start_dag=tree, max_indegree=max_indegree, return_type="dag", show_progress=False
        ).fit(data)
        edges = list(search.causal_graph_.edges())
    else:
        edges = []
    model = DiscreteBayesianNetwork(edges)
    model.add_nodes_from(data.columns)
    model.fit(
        data,
        estimator=DiscreteBayesianEstimator(
            state_names={k: v for k, v in state_names.items() if k in data.columns},
            prior_type="BDeu",
            equivalent_sample_size=equivalent_sample_size,
        ),
    )
    return FittedNetwork(model, target)
