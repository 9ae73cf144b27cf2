"""Occupant model core: numpy/numba only, no ROS, no files, no plots."""

from .layout import SAMPLE_FIELDS
from .params import ModelConfig, ParameterSet
from .stepper import EquilibriumError, SampleError, SimulationResult, StepOutput, Stepper

__all__ = [
    "SAMPLE_FIELDS", "ModelConfig", "ParameterSet", "Stepper", "StepOutput",
    "SimulationResult", "SampleError", "EquilibriumError",
]
