"""The shipped families from gentle to emergency braking (docs/validation/severity.md).

Every value is computed by the model at test time; the bounds are the model's severity
requirements (occupant_ros.tuning.calibration.SEVERITY_RULES), which the calibration searches
for. The curves are predictions: no volunteer figure exists below 1.1 g braking here.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import REPO

from occupant_ros.config import load_model_config
from occupant_ros.tuning._severity import lock_interval, severity_curve
from occupant_ros.tuning.calibration import SEVERITY_RULES
from occupant_ros.tuning.targets import load_targets

TARGETS = load_targets()
LOCK_G = load_model_config().belt.lock_acceleration / 9.81
# (model, set, rule) -> why the calibration could not meet it (docs/validation/calibration.md); checked to be
# still unmet, so the list cannot go stale
KNOWN_UNMET: dict[tuple[str, str, str], str] = {
    ("double", "DG", "gentle_braking_held"): "0.352, within 1 % of the bound: the family's compliant end; the search "
                                             "traded it for the figures",
}


@pytest.fixture(scope="module", params=["single", "double"])
def passenger(request):
    return severity_curve(TARGETS, request.param, "passenger")


def test_every_set_meets_the_severity_requirements(passenger) -> None:
    head = passenger.peaks["head"]
    for rule in SEVERITY_RULES:
        ratio = head[:, passenger.severities.index(rule.severity_g)] / head[:, passenger.severities.index(rule.reference_g)]
        for name, r in zip(passenger.sets, ratio):
            met = r <= rule.bound if rule.at_most else r >= rule.bound
            if (passenger.model, name, rule.name) in KNOWN_UNMET:
                assert not met, f"{passenger.model} {name} meets {rule.name} now ({r:.2f}): drop it from KNOWN_UNMET"
            else:
                assert met, f"{passenger.model} {name}: {rule.name} {r:.2f} ({'<=' if rule.at_most else '>='} {rule.bound})"


@pytest.mark.parametrize("case", ["passenger", "driver", "passenger_err"])
@pytest.mark.parametrize("model", ["single", "double"])
def test_braking_response_rises_with_severity_except_across_the_lock(model: str, case: str) -> None:
    curve = severity_curve(TARGETS, model, case)
    across = lock_interval(curve.severities, LOCK_G)
    assert across is not None
    for p, peaks in curve.peaks.items():
        step = np.diff(peaks, axis=1)
        step[:, across[0]] = 0.0  # the lock interval is documented in severity.md, not required to rise
        assert step.min() > -1e-4, f"{model} {case} {p}: the peak falls with severity outside the lock interval"


def test_severity_doc_explains_the_lock_threshold() -> None:
    text = (REPO / "docs" / "validation" / "severity.md").read_text(encoding="utf-8")
    assert "## Across the lock threshold" in text
    assert (REPO / "docs" / "validation" / "severity.png").is_file()
