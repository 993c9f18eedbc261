"""Reference predictors of the thesis, written against graspbench's public API exactly as an outside
submission would be, and registered through the same entry points (``graspbench.predictors``).

- :mod:`.adaboost`: AdaBoost on decision stumps, one-shot (chapter 3).
- :mod:`.svm`: RBF support vector machine with Platt probabilities, one-shot (chapter 3).
- :mod:`.hmm`: two-HMM classifier over the moment sequence, temporal (chapter 3).
- :mod:`.klr`: kernel logistic regression on touch and pose (chapter 4).
- :mod:`.bayesnet`: a discrete Bayesian network over table 5.1's variables (chapter 5), answering
  full and partial observation from one fitted network.
- :mod:`.neural`: beyond the thesis, a GRU over the moment sequence.
"""
