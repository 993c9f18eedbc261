"""Exceptions graspbench raises for bad input: each message is one line naming what is wrong."""

from __future__ import annotations


class GraspbenchError(Exception):
    """Base class; the CLI prints these as one line and exits non-zero instead of a traceback."""


class SchemaError(GraspbenchError):
    """A dataset or episode does not follow the grasp-episode schema."""


class DatasetError(GraspbenchError):
    """A dataset cannot be read (missing, truncated or corrupt files)."""


class ModalityError(GraspbenchError):
    """A predictor read a modality it did not declare, or that the task hides."""


class RegistryError(GraspbenchError):
    """A predictor cannot be found, loaded, or its name collides with another."""


class TaskError(GraspbenchError):
    """A benchmark task, its splits or a result record is unknown or does not fit the data."""


class SubmissionError(GraspbenchError):
    """A submission failed its checks, passed a sandbox limit, or left a fold failed; nothing was written."""
