"""urdf/occupant.urdf: its moving joints are ~/joint_states' names, and through them it puts T1, the
sternum and the head where the model does; it is installed to share and the launch file can start
robot_state_publisher with it."""

from __future__ import annotations

import ast
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from helpers import REPO
from test_launch import LAUNCH
from test_packaging import _setup_kwargs

from occupant_ros.config import load_model_config
from occupant_ros.model import body_points
from occupant_ros.node._messages import JOINT_NAMES

URDF = REPO / "urdf" / "occupant.urdf"
ROOT = "occupant_base"  # the node's default position_frame_id


def _robot() -> ET.Element:
    return ET.parse(URDF).getroot()


def _vec(text: str | None) -> np.ndarray:
    return np.array([float(v) for v in (text or "0 0 0").split()])


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix about a unit axis (Rodrigues)."""
    k = axis / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _rpy(rpy: np.ndarray) -> np.ndarray:
    r, p, y = rpy
    return _rotation(np.array([0, 0, 1.0]), y) @ _rotation(np.array([0, 1.0, 0]), p) @ _rotation(np.array([1.0, 0, 0]), r)


def forward_kinematics(robot: ET.Element, positions: dict[str, float]) -> dict[str, np.ndarray]:
    """Every link's origin in the root link, for the given joint positions (mimic joints followed)."""
    joints = {j.get("name"): j for j in robot.findall("joint")}
    by_child = {j.find("child").get("link"): j for j in joints.values()}

    def angle(j: ET.Element) -> float:
        mimic = j.find("mimic")
        if mimic is not None:
            return float(mimic.get("multiplier", "1")) * angle(joints[mimic.get("joint")]) + float(mimic.get("offset", "0"))
        return positions[j.get("name")] if j.get("type") != "fixed" else 0.0

    def pose(link: str) -> tuple[np.ndarray, np.ndarray]:
        if link not in by_child:
            return np.eye(3), np.zeros(3)
        j = by_child[link]
        R, t = pose(j.find("parent").get("link"))
        origin = j.find("origin")
        R_o = _rpy(_vec(origin.get("rpy") if origin is not None else None))
        t_o = _vec(origin.get("xyz") if origin is not None else None)
        R_j = R @ R_o
        if j.get("type") != "fixed":
            R_j = R_j @ _rotation(_vec(j.find("axis").get("xyz")), angle(j))
        return R_j, t + R @ t_o

    return {link.get("name"): pose(link.get("name"))[1] for link in robot.findall("link")}


def test_the_moving_joints_are_the_ones_joint_states_publishes() -> None:
    robot = _robot()
    moving = [j.get("name") for j in robot.findall("joint")
              if j.get("type") != "fixed" and j.find("mimic") is None]
    assert sorted(moving) == sorted(JOINT_NAMES)
    # one tree from the root the positions are stamped in
    children = {j.find("child").get("link") for j in robot.findall("joint")}
    roots = {link.get("name") for link in robot.findall("link")} - children
    assert roots == {ROOT}


@pytest.mark.parametrize("q", [(math.pi / 2, math.pi / 2, math.pi / 2), (1.2, 1.9, 0.7), (0.4, 2.6, 1.4)])
def test_through_the_joints_the_urdf_puts_the_body_where_the_model_does(q: tuple[float, float, float]) -> None:
    frames = forward_kinematics(_robot(), dict(zip(JOINT_NAMES, q)))
    points = body_points(load_model_config("double"), np.array(q))
    for link, point in (("occupant_hip", points.hip), ("occupant_t1", points.t1),
                        ("occupant_sternum", points.sternum), ("occupant_head", points.head)):
        assert np.allclose(frames[link], point, atol=1e-9), (link, "regenerate with tools/make_urdf.py")


def test_the_urdf_is_installed_to_share() -> None:
    shared = {tuple(ast.literal_eval(a) for a in n.args) for n in ast.walk(_setup_kwargs()["data_files"])
              if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "_share"}
    assert ("urdf", "*.urdf") in shared


def test_the_launch_file_starts_robot_state_publisher_only_when_asked() -> None:
    tree = ast.parse(LAUNCH.read_text(encoding="utf-8"))
    declared = {n.args[0].value: {k.arg: k.value for k in n.keywords} for n in ast.walk(tree)
                if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "DeclareLaunchArgument"}
    assert ast.literal_eval(declared["robot_state_publisher"]["default_value"]) == "false"
    text = LAUNCH.read_text(encoding="utf-8")
    assert '"robot_state_publisher"' in text and "urdf/occupant.urdf" in text
