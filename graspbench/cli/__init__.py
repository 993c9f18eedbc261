"""The ``graspbench`` command: one module per core subcommand, and the others found by entry point.

May import: anything in graspbench (it sits on top of the core).
"""
