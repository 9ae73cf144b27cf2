"""Occupant model core: numpy/numba only, no ROS, no files, no plots."""

from ._forecast import VARIANTS, ForecastError, ForecastResult, Profile
from ._geometry import BodyPoints, RestraintPoints, belt_pull, belt_pulls, body_points, envelope, restraint_points
from ._stability import PostureStiffness, gravity_stiffness, posture_stiffness, returns_to_posture, settle_time
from .layout import N_SAMPLE, N_SUMMARY, SAMPLE_FIELDS, SUMMARY_FIELDS, Out, Sample, Summary
from .params import BodyScale, ModelConfig, ParameterSet
from .stepper import EquilibriumError, SampleError, SimulationResult, StepOutput, Stepper

__all__ = [
    "Sample", "N_SAMPLE", "SAMPLE_FIELDS", "ModelConfig", "ParameterSet", "BodyScale", "Stepper", "StepOutput",
    "SimulationResult", "SampleError", "EquilibriumError",
    "BodyPoints", "RestraintPoints", "belt_pull", "belt_pulls", "body_points", "restraint_points", "envelope",
    "Summary", "N_SUMMARY", "SUMMARY_FIELDS", "Out",
    "Profile", "ForecastResult", "ForecastError", "VARIANTS",
    "PostureStiffness", "posture_stiffness", "gravity_stiffness", "settle_time", "returns_to_posture",
]
