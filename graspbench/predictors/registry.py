"""Find predictors: installed entry points in ``graspbench.predictors``, or ``path/to/file.py:Class``.

Entry points resolve lazily (nothing is imported until a predictor is asked for). Two
distributions registering the same name, or a file whose card name is taken by an installed
predictor, is an error rather than one silently shadowing the other.

Examples
--------
A package registers its predictor in its ``pyproject.toml``::

    [project.entry-points."graspbench.predictors"]
    my-predictor = "my_package.predictor:MyPredictor"

>>> from graspbench.predictors.registry import resolve_predictor
>>> cls = resolve_predictor("examples/total_pressure.py:TotalPressure")  # doctest: +SKIP
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
from pathlib import Path

from graspbench.errors import RegistryError
from graspbench.predictors.contract import contract_problems, predictor_card
from graspbench.utils.names import did_you_mean
from graspbench.utils.plugins import origin, registered

GROUP = "graspbench.predictors"


def available_predictors() -> dict:
    """Installed predictors by name; raises ``RegistryError`` on a name registered twice."""
    return registered(GROUP, "predictor")


def _load_file_class(spec: str) -> type:
    path_str, _, class_name = spec.rpartition(":")
    path = Path(path_str)
    if not path.is_file():
        raise RegistryError(f"{path}: no such predictor file")
    module_name = "graspbench_submission_" + hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:12]
    module_spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(module_spec)
    sys.modules[module_name] = module  # dataclasses and pickle look classes up here
    try:
        module_spec.loader.exec_module(module)
    except Exception as exc:  # the file is someone else's code: report, don't crash
        del sys.modules[module_name]
        raise RegistryError(f"{path}: importing failed ({type(exc).__name__}: {exc})") from exc
    # Worker processes (loky, dask) cannot import this module by its made-up name: send its
    # classes by value instead.
    import cloudpickle

    cloudpickle.register_pickle_by_value(module)
    try:
        return getattr(module, class_name)
    except AttributeError:
        defined = sorted(n for n, v in vars(module).items() if isinstance(v, type) and v.__module__ == module_name)
        hint = did_you_mean(class_name, defined)
        listed = f"; it defines {', '.join(defined)}" if defined else "; it defines no class"
        raise RegistryError(f"{path}: no class {class_name!r}{hint}{listed}") from None


def resolve_predictor(spec: str) -> type:
    """The predictor class named by ``spec``, checked against the contract's static part.

    Parameters
    ----------
    spec : str
        An installed predictor's entry-point name (``graspbench predictors``) or ``path/to/file.py:Class``.

    Returns
    -------
    type
        The predictor class (instantiate it with its parameters).
    """
    registry = available_predictors()
    if ".py:" in spec:
        cls = _load_file_class(spec)
        card = getattr(cls, "card", None)
        name = getattr(card, "name", None)
        if name in registry:
            raise RegistryError(f"{spec}: predictor name {name!r} collides with the installed {origin(registry[name])}")
    else:
        if spec not in registry:
            known = ", ".join(registry) or "none installed"
            hint = did_you_mean(spec, registry)
            raise RegistryError(f"unknown predictor {spec!r}{hint}; installed: {known}; or give path/to/file.py:Class")
        try:
            cls = registry[spec].load()
        except Exception as exc:
            raise RegistryError(f"predictor {spec!r}: loading {registry[spec].value} failed ({exc})") from exc
    problems = contract_problems(cls)
    if problems:
        raise RegistryError(f"{spec}: does not follow the predictor contract: {'; '.join(problems)}")
    return cls


def make_predictor(spec: str, **params):
    """Instantiate the predictor named by ``spec`` with ``params``."""
    cls = resolve_predictor(spec)
    return cls(**params)


__all__ = ["GROUP", "available_predictors", "make_predictor", "predictor_card", "resolve_predictor"]
