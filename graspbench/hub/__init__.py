"""The hub room: named datasets and where they come from.

Owns the catalogue, downloads (Hub, HTTP, ``file://``) and their archives, regeneration through
a rig's recipe, publishing to the Hub, and :func:`graspbench.load`'s resolution of names.

May import: graspbench.data, graspbench.rigs, graspbench.errors, graspbench.utils, graspbench.version.
"""
