"""The experiments room: what is run with the predictors rather than a predictor itself.

The thesis reproduction (:mod:`experiments.reproduce`, ``graspbench reproduce thesis``), what each
task measures (:mod:`experiments.task_measures`), chapter 5's full and partial observation
(:mod:`experiments.chapter5`), the sensor-shift track (:mod:`experiments.sensor_shift`), the two-loop
adaptation (:mod:`experiments.adaptation`) and the closed loop of algorithms 1-2
(:mod:`experiments.closed_loop`, ``graspbench operate``). Imports graspbench and the baselines.
"""
