"""scikit-learn's logistic regression with the inverse regularisation ``C`` the test predictors search over.

scikit-learn 1.10 (what Python 3.12 resolves) replaced ``C`` by ``alpha = 1 / C`` and warns on ``C``,
which the suite turns into an error; 1.9 (Python 3.11) has no ``alpha``.
"""

from __future__ import annotations

import inspect

from sklearn.linear_model import LogisticRegression


def logistic(C: float = 1.0, **kw) -> LogisticRegression:
    """``LogisticRegression(C=C, **kw)`` in either scikit-learn."""
    if "alpha" in inspect.signature(LogisticRegression).parameters:
        return LogisticRegression(alpha=1.0 / C, **kw)
    return LogisticRegression(C=C, **kw)
