"""Small helpers every room uses: atomic file writes, provenance, plug-in lookup, headless plotting.

May import: graspbench.errors, graspbench.version.
"""
