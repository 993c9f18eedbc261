"""The outcome rule: which highest stage of the outcome test makes a grasp *stable*.

One definition for every rig. The simulated recipes run one of three tests (thesis 3.4.3 and 5.2),
and a teleoperated trial is labelled by the same rule, whether the rig's own test ran or the
operator pressed the highest stage reached:

=========  ======================================================  ===============
test       stages tried                                            stable from
=========  ======================================================  ===============
staged     reached, lifted, transported, rotated, pushed            rotated
lift       reached, lifted (chapter 4)                              lifted
tasks      reached, lifted, transported, rotations (chapter 5)      transported
=========  ======================================================  ===============

A dataset names its test in ``meta/graspbench_source.json`` (``recorded.outcome_test``); its card
states the rule, and :func:`graspbench.data.validate.validate` checks every episode's label
against its stage by it.

Examples
--------
>>> label_of("lifted", "staged"), label_of("rotated", "staged"), label_of("lifted", "lift")
('unstable', 'stable', 'stable')
>>> rule_text("staged")
'stable once at least rotated (the staged outcome test)'
"""

from __future__ import annotations

from graspbench.data.schema import STAGES
from graspbench.errors import SchemaError

STABLE_FROM = {"staged": "rotated", "lift": "lifted", "tasks": "transported"}


def label_of(stage: str, test: str) -> str:
    """``"stable"`` when ``stage`` is at least the one ``test`` needs, else ``"unstable"``."""
    if test not in STABLE_FROM:
        raise SchemaError(f"outcome test {test!r}: known {', '.join(STABLE_FROM)}")
    if stage not in STAGES:
        raise SchemaError(f"stage {stage!r}: known {', '.join(STAGES)}")
    return "stable" if STAGES.index(stage) >= STAGES.index(STABLE_FROM[test]) else "unstable"


def rule_text(test: str) -> str:
    """The rule in words, as a dataset card states it."""
    if test not in STABLE_FROM:
        raise SchemaError(f"outcome test {test!r}: known {', '.join(STABLE_FROM)}")
    return f"stable once at least {STABLE_FROM[test]} (the {test} outcome test)"
