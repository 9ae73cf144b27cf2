"""occupant_lifecycle_node as a separate process, driven through lifecycle_msgs services as an orchestrator does."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager

import pytest
from geometry_msgs.msg import Vector3Stamped
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rcl_interfaces.srv import SetParameters
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_helpers import RELIABLE, braking_through_node, spinning_node, stop_process, wait_for
from sensor_msgs.msg import Imu
from test_node_process import node_env

pytestmark = pytest.mark.ros

NS = 1_000_000_000
NODE = "/lc/occupant_node"


class Orchestrator:
    def __init__(self, node: Node) -> None:
        self.node = node
        self.change = self.node.create_client(ChangeState, f"{NODE}/change_state")
        self.get = self.node.create_client(GetState, f"{NODE}/get_state")
        self.params = self.node.create_client(SetParameters, f"{NODE}/set_parameters")

    def answering(self) -> bool:
        """Until get_state is answered once: DDS can match a service's request path before its
        response path, and a request sent in between is never answered (a lost round trip, not a
        slow node), so this idempotent request is repeated until one comes back."""
        assert self.get.wait_for_service(timeout_sec=120.0)
        for _ in range(60):
            fut = self.get.call_async(GetState.Request())
            if wait_for(fut.done, timeout=2.0):
                return True
            self.get.remove_pending_request(fut)
        return False

    def _call(self, client, request):
        assert client.wait_for_service(timeout_sec=120.0)
        fut = client.call_async(request)
        assert wait_for(fut.done)
        return fut.result()

    def state(self) -> int:
        return self._call(self.get, GetState.Request()).current_state.id

    def transition(self, tid: int) -> bool:
        return self._call(self.change, ChangeState.Request(transition=Transition(id=tid))).success

    def set(self, **values) -> list:
        req = SetParameters.Request(parameters=[Parameter(k, value=v).to_parameter_msg() for k, v in values.items()])
        return self._call(self.params, req).results


@contextmanager
def orchestrating() -> Iterator[Orchestrator]:
    """An orchestrator of the managed node in /lc, spun, once that node answers get_state."""
    with spinning_node("orchestrator", "lc") as node:
        orch = Orchestrator(node)
        assert orch.answering(), "the managed node's get_state never answered"
        yield orch


@pytest.fixture()
def lifecycle():
    p = subprocess.Popen([sys.executable, "-c", "from occupant_ros.node import lifecycle_main; lifecycle_main()",
                          "--ros-args", "-r", "__ns:=/lc", "-p", "model:=triple"],
                         env=node_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        with orchestrating() as orch:
            yield p, orch
    finally:
        if p.poll() is None:
            p.kill()
        p.wait(timeout=10)


def test_configure_activate_deactivate_cleanup_through_the_services(lifecycle):
    p, orch = lifecycle
    node = orch.node
    heads: list[Vector3Stamped] = []
    node.create_subscription(Vector3Stamped, "head_displacement", heads.append, RELIABLE)
    imu_pub = node.create_publisher(Imu, "imu", RELIABLE)

    assert orch.state() == State.PRIMARY_STATE_UNCONFIGURED
    assert node.count_publishers("/lc/head_displacement") == 0  # nothing exists before configure
    # configure checks the parameters: model:=triple from the command line fails it, nothing is built
    assert not orch.transition(Transition.TRANSITION_CONFIGURE)
    assert orch.state() == State.PRIMARY_STATE_UNCONFIGURED
    (ok,) = orch.set(model="double")
    assert ok.successful, ok.reason
    (bad,) = orch.set(parameter_set="nonexistent")
    assert not bad.successful and "nonexistent" in bad.reason
    assert orch.transition(Transition.TRANSITION_CONFIGURE)
    assert orch.state() == State.PRIMARY_STATE_INACTIVE
    assert wait_for(lambda: node.count_publishers("/lc/head_displacement") == 1)
    assert imu_pub.get_subscription_count() == 0  # inactive: no input taken, so nothing published

    assert orch.transition(Transition.TRANSITION_ACTIVATE)
    assert orch.state() == State.PRIMARY_STATE_ACTIVE
    assert wait_for(lambda: imu_pub.get_subscription_count() == 1)
    n = 300
    got, _, _, ref = braking_through_node(imu_pub, heads, n)
    assert max(abs(h.vector.x - ref[k, 0]) for k, h in enumerate(got)) <= 1e-9 and abs(ref[-1, 0]) > 0.005

    assert orch.transition(Transition.TRANSITION_DEACTIVATE)
    assert orch.state() == State.PRIMARY_STATE_INACTIVE
    assert wait_for(lambda: imu_pub.get_subscription_count() == 0)  # input released: nothing more published
    assert orch.transition(Transition.TRANSITION_CLEANUP)
    assert orch.state() == State.PRIMARY_STATE_UNCONFIGURED
    assert wait_for(lambda: node.count_publishers("/lc/head_displacement") == 0)  # outputs released
    # and again: configure after cleanup builds everything anew
    assert orch.transition(Transition.TRANSITION_CONFIGURE)
    assert wait_for(lambda: node.count_publishers("/lc/head_displacement") == 1)
    assert orch.transition(Transition.TRANSITION_INACTIVE_SHUTDOWN)
    assert orch.state() == State.PRIMARY_STATE_FINALIZED
    assert wait_for(lambda: node.count_publishers("/lc/head_displacement") == 0)
    err = stop_process(p)
    assert "configure refused: model: 'triple' is not one of single, double" in err
