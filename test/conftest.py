"""Test-session setup: keep DDS on loopback in a private domain, tame hypothesis for JIT code."""

from __future__ import annotations

import os
import sys

from hypothesis import HealthCheck, settings

# Must run before any test imports rclpy: DDS reads these at rclpy.init().
# A pid-derived domain keeps parallel test runs of several developers apart. A domain given
# from outside (a CI's isolation, colcon test) is kept when it is in the 0-101 range that
# needs no ephemeral ports; beyond it the tests choose their own.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
_given = os.environ.get("ROS_DOMAIN_ID", "")
if not (_given.isdigit() and int(_given) <= 101):
    os.environ["ROS_DOMAIN_ID"] = str(1 + os.getpid() % 100)
# The ROS wheels install their ament index under the interpreter prefix.
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

# deadline=None: the first call of a numba kernel compiles for seconds.
settings.register_profile(
    "occupant",
    deadline=None,
    max_examples=50,
    suppress_health_check=[HealthCheck.too_slow],
)
# For a longer local hunt: OCCUPANT_HYPOTHESIS_PROFILE=thorough make test
settings.register_profile("thorough", parent=settings.get_profile("occupant"), max_examples=1000)
settings.load_profile(os.environ.get("OCCUPANT_HYPOTHESIS_PROFILE", "occupant"))
