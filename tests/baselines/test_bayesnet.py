"""The Bayesian-network baseline: structure recovery, exact inference, partial observation, training-only fits."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("pgmpy")

from baselines.bayesnet import BayesNetStability, learn_network  # noqa: E402
from graspbench.data.synthetic import write_synthetic_dataset  # noqa: E402

# A known network over the stability node and three variables: S -> A, S -> B, B -> C.
TRUE_EDGES = {("S", "A"), ("S", "B"), ("B", "C")}
STATES = {"S": [0, 1], "A": [0, 1, 2], "B": [0, 1], "C": [0, 1, 2]}


def _sample(n, seed):
    rng = np.random.default_rng(seed)
    s = rng.random(n) < 0.5
    a = np.where(s, rng.choice(3, n, p=[0.1, 0.2, 0.7]), rng.choice(3, n, p=[0.6, 0.3, 0.1]))
    b = np.where(s, rng.random(n) < 0.8, rng.random(n) < 0.15)
    c = np.where(b, rng.choice(3, n, p=[0.1, 0.1, 0.8]), rng.choice(3, n, p=[0.7, 0.2, 0.1]))
    return pd.DataFrame({"S": s.astype(int), "A": a, "B": b.astype(int), "C": c})


def _skeleton(edges):
    return {frozenset(e) for e in edges}


def _enumerate(network, target, evidence):
    """P(target | evidence) by summing the full joint, the product of every CPD, over all states."""
    model = network.model
    names = list(model.nodes)
    states = {v: list(model.get_cpds(v).state_names[v]) for v in names}
    totals = {s: 0.0 for s in states[target]}
    for combo in itertools.product(*(states[v] for v in names)):
        point = dict(zip(names, combo))
        if any(point[k] != v for k, v in evidence.items()):
            continue
        p = 1.0
        for v in names:
            cpd = model.get_cpds(v)
            index = tuple(cpd.state_names[u].index(point[u]) for u in cpd.variables)
            p *= cpd.values[index]
        totals[point[target]] += p
    z = sum(totals.values())
    return np.array([totals[s] / z for s in network.states])


def test_structure_learning_recovers_the_edges_of_a_known_network():
    network = learn_network(_sample(4000, 0), STATES)
    assert _skeleton(network.edges) == _skeleton(TRUE_EDGES)


@pytest.mark.parametrize("evidence", [{"A": 2, "B": 1, "C": 0}, {"A": 0}, {"C": 2}, {}])
def test_inference_matches_enumeration_of_the_joint(evidence):
    """Full and partial evidence: the unobserved variables are summed out exactly."""
    network = learn_network(_sample(800, 1), STATES)
    np.testing.assert_allclose(network.posterior(evidence), _enumerate(network, "S", evidence), rtol=1e-9, atol=1e-12)


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """60 synthetic episodes, and the first 40 of them written as a dataset of their own."""
    base = tmp_path_factory.mktemp("bn")
    return write_synthetic_dataset(base / "sixty", n_episodes=60, seed=4), write_synthetic_dataset(
        base / "forty", n_episodes=40, seed=4
    )


def test_partial_observation_marginalises_exactly_what_is_not_known_before_execution(synthetic):
    ds, _ = synthetic
    model = BayesNetStability(variables=("obcl", "npos", "fcon", "iC"), n_states=3).fit(ds[:40], ds.labels[:40])
    test = ds[40:]
    partial = model.predict_proba_partial(test.restrict(["object", "pose"]))  # touch and joints are not readable
    for row, ev in zip(partial, model.evidence(test, ["obcl", "npos"])):
        np.testing.assert_allclose(row, _enumerate(model.network_, "S", ev), rtol=1e-9, atol=1e-12)
    full = model.predict_proba(test)
    for row, ev in zip(full, model.evidence(test, model.variables)):
        np.testing.assert_allclose(row, _enumerate(model.network_, "S", ev), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(full.sum(1), 1) and np.testing.assert_allclose(partial.sum(1), 1)


def test_the_discretisation_is_fitted_on_training_episodes_only(synthetic):
    """Fitted on the first 40 of 60 episodes, or on a dataset holding only those 40: the same model."""
    sixty, forty = synthetic
    a = BayesNetStability(n_states=3).fit(sixty[:40], sixty.labels[:40])
    b = BayesNetStability(n_states=3).fit(forty, forty.labels)
    for name in a.variables:
        da, db = a.discretisers_[name], b.discretisers_[name]
        if hasattr(da, "mixture_"):
            np.testing.assert_array_equal(da.mixture_.means_, db.mixture_.means_)
    assert a.network_.edges == b.network_.edges
    np.testing.assert_array_equal(a.predict_proba(sixty[40:]), b.predict_proba(sixty[40:]))
    means = {n: d.mixture_.means_.copy() for n, d in a.discretisers_.items() if hasattr(d, "mixture_")}
    a.predict_proba(sixty)  # predicting never refits
    assert all(np.array_equal(a.discretisers_[n].mixture_.means_, m) for n, m in means.items())


def test_the_harness_scores_the_bn_on_full_and_partial_observation(synthetic):
    from graspbench.harness.evaluate import evaluate
    from graspbench.harness.results import main_score
    from graspbench.harness.tasks import Task

    ds, _ = synthetic
    task = Task(
        "bn-partial",
        1,
        "synthetic",
        protocol={"kind": "holdout", "repeats": 3, "test_size": 0.2, "inner": 2},
        partial_modalities=("object", "pose"),
        main_score="roc_auc",
    )
    record = evaluate(BayesNetStability(), task, ds)
    assert record["failed"] == [] and record["run"]["partial_modalities"] == ["object", "pose"]
    partial = record["variant_summary"]["partial_observation"][""]["roc_auc"]["mean"]
    assert 0 <= partial <= 1 and 0 <= main_score(record)["mean"] <= 1


def test_variable_selection_keeps_obcl_and_npos_and_two_per_group_from_training_episodes(synthetic):
    from graspbench.features.grasp_variables import VARIABLES

    sixty, forty = synthetic
    variables = ("obcl", "size", "npos", "rad", "dir", "fcon", "iC", "iG")
    a = BayesNetStability(variables=variables, n_states=3, select=True).fit(sixty[:40], sixty.labels[:40])
    assert {"obcl", "npos"} <= set(a.variables_) <= set(variables)
    assert all(sum(VARIABLES[v].group == g for v in a.variables_) <= 2 for g in "OAH")
    b = BayesNetStability(variables=variables, n_states=3, select=True).fit(forty, forty.labels)
    assert a.variables_ == b.variables_  # chosen from the 40 training episodes alone
    assert a.predict_proba(sixty[40:]).shape == (20, 2)
