"""The data room: the grasp-episode schema on LeRobot datasets and everything that reads or writes it.

Owns the schema and hand descriptions, the writer, the loader (:class:`GraspDataset`), the
modality vocabulary, validation, content fingerprints, dataset cards, the side tables of a
recording (contacts, lift poses), synthetic datasets and episode figures.

May import: graspbench.errors, graspbench.utils, graspbench.version.
"""
