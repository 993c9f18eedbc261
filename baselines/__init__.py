"""Reference predictors of the thesis (AdaBoost, SVM, HMM, KLR, BN), written against graspbench's
public API exactly as an outside submission would be.

Not built yet: the baselines land with issue 4 (and the Bayesian network with issue 8).
"""
