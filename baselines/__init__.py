"""Reference predictors of the thesis, written against graspbench's public API exactly as an outside
submission would be, and registered through the same entry points (``graspbench.predictors``).

- :mod:`.adaboost`: AdaBoost on decision stumps, one-shot (chapter 3).
- :mod:`.svm`: RBF support vector machine with Platt probabilities, one-shot (chapter 3).
- :mod:`.hmm`: two-HMM classifier over the moment sequence, temporal (chapter 3).
- :mod:`.klr`: kernel logistic regression on touch and pose (chapter 4).

The Bayesian network of chapter 5 is not built yet (issue 8); nor is a neural baseline.
"""
