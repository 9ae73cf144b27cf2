"""Independent symbolic check of the compiled equations of motion.

The kernel assembles M(q) qdd = rhs from per-mass Cartesian forces (gravity,
system force, Euler, Coriolis, centripetal, restraints) mapped through each
mass's Jacobian. Here sympy derives the same system from scratch, from the
*inertial* Lagrangian of point masses on a pendulum whose hip point translates
and whose frame yaws, so the fictitious forces are produced by the
differentiation rather than written down. docs/equations.md has the derivation.

The restraint forces are re-derived from their geometric descriptions (belt
through D-ring and buckle, three-plane seat, arms spring-damper) and mapped to
generalized forces with the symbolic sternum Jacobian.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest
import sympy as sp

from occupant_ros.config import load_model_config
from occupant_ros.model import _dynamics, _integration, posture_stiffness
from occupant_ros.model import layout as L
from occupant_ros.model.layout import Param as P
from occupant_ros.model.params import pack

RTOL = 1e-9
N_STATES = 24
DEG = math.pi / 180.0
RESTRAINTS_OFF = {"seat.enabled": False, "belt.enabled": False}


# --- symbolic derivation ---------------------------------------------------------
@dataclass(frozen=True)
class SymbolicModel:
    """Lambdified M(q), free rhs and sternum kinematics of one pendulum model."""

    ndof: int
    mass_matrix: Callable[..., object]  # (q, qd, frame, params, nuisance) -> (n, n)
    rhs_free: Callable[..., object]  # same arguments -> (n,)
    sternum: Callable[..., object]  # (q, a_s) -> P_s (3,)
    sternum_jacobian: Callable[..., object]  # (q, a_s) -> dP_s/dq (3, n)
    param_slots: tuple[P, ...]  # kernel parameter slots of the params argument, in order
    gravity_hessian: Callable[..., object]  # (q, params) -> d2V_gravity/dq2 (n, n)
    spring_hessian: Callable[..., object]  # (q, params) -> d2V_springs/dq2 (n, n)


def _e(theta: sp.Expr, phi: sp.Expr) -> sp.Matrix:
    return sp.Matrix([sp.cos(theta), sp.sin(theta) * sp.cos(phi), sp.sin(theta) * sp.sin(phi)])


def derive(ndof: int, neck: str = "vehicle") -> SymbolicModel:
    """Lagrange's equations of the inertial point-mass system, in vehicle coordinates.

    Inertial position of mass j: R_j = R_hip(t) + Rot_z(psi(t)) P_j(q(t)).
    ndof = 2: one mass (sternum) on rod 1; ndof = 3: sternum plus head hinged
    at T1 by rod 2. neck = "vehicle": the neck spring-damper acts on theta2;
    "torso": on the hinge angle theta2 - theta1 (ndof = 3 only).
    """
    t = sp.Symbol("t")
    qf = [sp.Function(f"q{i}")(t) for i in range(ndof)]
    xh, yh, psi = (sp.Function(n)(t) for n in ("X_hip", "Y_hip", "psi"))
    q = sp.symbols(f"q0:{ndof}")
    qd = sp.symbols(f"qd0:{ndof}")
    qdd = sp.symbols(f"qdd0:{ndof}")
    ax, ay, w, wd = sp.symbols("ax ay w wd")
    psi_s, xh_s, yh_s, vxh, vyh = sp.symbols("psi_s xh_s yh_s vxh vyh")
    slots = [P.STERNUM_MASS, P.STERNUM_DISTANCE, P.GRAVITY, P.K_THETA1, P.K_PHI,
             P.REST_THETA1, P.REST_PHI, P.C_THETA1, P.C_PHI]
    if ndof == 3:
        slots += [P.HEAD_MASS, P.HEAD_A, P.HEAD_B, P.K_THETA2, P.REST_THETA2, P.C_THETA2]
    par = {slot: sp.Symbol(slot.name.lower()) for slot in slots}
    stiffness = (P.K_THETA1, P.K_PHI, P.K_THETA2)
    damping = (P.C_THETA1, P.C_PHI, P.C_THETA2)
    rest = (P.REST_THETA1, P.REST_PHI, P.REST_THETA2)

    rot = sp.Matrix([[sp.cos(psi), -sp.sin(psi), 0], [sp.sin(psi), sp.cos(psi), 0], [0, 0, 1]])
    hip = sp.Matrix([xh, yh, 0])
    e1 = _e(qf[0], qf[1])
    bodies = [(par[P.STERNUM_MASS], par[P.STERNUM_DISTANCE] * e1)]
    if ndof == 3:
        bodies.append((par[P.HEAD_MASS], par[P.HEAD_A] * e1 + par[P.HEAD_B] * _e(qf[2], qf[1])))

    kinetic = sp.Integer(0)
    potential = sp.Integer(0)
    for m, pos in bodies:
        r_in = hip + rot * pos
        v_in = r_in.diff(t)
        kinetic += sp.Rational(1, 2) * m * v_in.dot(v_in)
        potential += m * par[P.GRAVITY] * r_in[2]
    gravity_potential = potential
    # spring-damper coordinates: each generalized coordinate, or for a
    # torso-relative neck the hinge angle between the rods
    sprung = list(qf)
    sprung_rest = [par[rest[i]] for i in range(ndof)]
    if neck == "torso":
        assert ndof == 3
        sprung[2] = qf[2] - qf[0]
        sprung_rest[2] = par[rest[2]] - par[rest[0]]
    for i in range(ndof):
        potential += sp.Rational(1, 2) * par[stiffness[i]] * (sprung[i] - sprung_rest[i]) ** 2
    rayleigh = sum(sp.Rational(1, 2) * par[damping[i]] * sprung[i].diff(t) ** 2 for i in range(ndof))
    lagrangian = kinetic - potential

    # hip acceleration is given in vehicle axes: R_hip'' = Rot_z(psi) (ax, ay, 0)
    a_hip = rot.subs(psi, psi_s) * sp.Matrix([ax, ay, 0])
    second = {xh.diff(t, 2): a_hip[0], yh.diff(t, 2): a_hip[1], psi.diff(t, 2): wd}
    second.update({qf[i].diff(t, 2): qdd[i] for i in range(ndof)})
    first = {xh.diff(t): vxh, yh.diff(t): vyh, psi.diff(t): w}
    first.update({qf[i].diff(t): qd[i] for i in range(ndof)})
    zeroth = {xh: xh_s, yh: yh_s, psi: psi_s}
    zeroth.update({qf[i]: q[i] for i in range(ndof)})

    equations = []
    for i in range(ndof):
        qdot_i = qf[i].diff(t)
        eq = (lagrangian.diff(qdot_i).diff(t) - lagrangian.diff(qf[i]) + rayleigh.diff(qdot_i))
        eq = eq.subs(second).subs(first).subs(zeroth)
        equations.append(sp.expand(eq))
    eqs = sp.Matrix(equations)
    mass = eqs.jacobian(qdd)
    rhs = -eqs.subs({s: 0 for s in qdd})
    assert not (mass.free_symbols | rhs.free_symbols) & set(qdd), "EoM must be linear in qdd"

    # nuisance: absolute yaw, hip position and inertial hip velocity must drop out
    nuisance = (psi_s, xh_s, yh_s, vxh, vyh)
    args = (q, qd, (ax, ay, w, wd), tuple(par[slot] for slot in slots), nuisance)
    a_s = par[P.STERNUM_DISTANCE]
    p_s = a_s * _e(q[0], q[1])
    v_gravity = gravity_potential.subs(zeroth)
    v_springs = (potential - gravity_potential).subs(zeroth)
    static_args = (q, tuple(par[slot] for slot in slots))
    return SymbolicModel(
        ndof=ndof,
        mass_matrix=sp.lambdify(args, mass, modules="numpy", cse=True),
        rhs_free=sp.lambdify(args, rhs, modules="numpy", cse=True),
        sternum=sp.lambdify((q, a_s), p_s, modules="numpy"),
        sternum_jacobian=sp.lambdify((q, a_s), p_s.jacobian(q), modules="numpy"),
        param_slots=tuple(slots),
        gravity_hessian=sp.lambdify(static_args, sp.hessian(v_gravity, q), modules="numpy"),
        spring_hessian=sp.lambdify(static_args, sp.hessian(v_springs, q), modules="numpy"),
    )


@pytest.fixture(scope="module")
def symbolic() -> dict[str, SymbolicModel]:
    return {"single": derive(2), "double": derive(3), "double-torso": derive(3, neck="torso")}


# --- helpers ---------------------------------------------------------------------
def _params(model: str, occupant: str = "passenger", overrides: dict | None = None) -> np.ndarray:
    # derive(3) is the vehicle-relative neck; the torso-relative tests ask for theirs explicitly
    # the symbolic springs are linear: the torso's torque limit has its own test
    cfg = load_model_config(model=model, occupant=occupant,
                            overrides={"neck.reference": "vehicle", "muscles.torso_torque_limit": 1e5,
                                       **(overrides or {})})
    return pack(cfg)


def _sym_params(sym: SymbolicModel, p: np.ndarray) -> tuple[float, ...]:
    return tuple(float(p[slot]) for slot in sym.param_slots)


def _random_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = np.array([rng.uniform(80, 130), rng.uniform(60, 120), rng.uniform(50, 120)]) * DEG
    qd = rng.uniform(-3.0, 3.0, 3)
    frame = np.array([rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(-1, 1), rng.uniform(-5, 5)])
    return q, qd, frame


def _nuisance(rng: np.random.Generator) -> tuple[float, ...]:
    return (rng.uniform(-math.pi, math.pi), *rng.uniform(-50, 50, 2), *rng.uniform(-30, 30, 2))


def _kernel(q, qd, frame, p, tension: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    mm = np.full((3, 3), np.nan)
    rhs = np.full(3, np.nan)
    _dynamics.mass_matrix_and_forces(q, qd, frame, p, tension, mm, rhs)
    return mm, rhs


def _expected(sym: SymbolicModel, q, qd, frame, p, rng) -> tuple[np.ndarray, np.ndarray]:
    n = sym.ndof
    args = (q[:n], qd[:n], frame, _sym_params(sym, p), _nuisance(rng))
    mm = np.array(sym.mass_matrix(*args), dtype=float)
    rhs = np.array(sym.rhs_free(*args), dtype=float).reshape(n)
    return mm, rhs


def _close(actual: np.ndarray, expected: np.ndarray, what: str) -> None:
    # relative per entry, with an absolute floor at the quantity's own scale
    scale = float(np.max(np.abs(expected)))
    np.testing.assert_allclose(actual, expected, rtol=RTOL, atol=RTOL * scale, err_msg=what)


def _check_inert_theta2(mm: np.ndarray, rhs: np.ndarray) -> None:
    assert mm[2, 2] == 1.0
    assert mm[0, 2] == mm[2, 0] == mm[1, 2] == mm[2, 1] == 0.0
    assert rhs[2] == 0.0


def _sternum(sym: SymbolicModel, q: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sternum position (3,) and Jacobian (3, ndof) from the symbolic kinematics."""
    n = sym.ndof
    pos = np.array(sym.sternum(q[:n], p[P.STERNUM_DISTANCE]), dtype=float).reshape(3)
    jac = np.array(sym.sternum_jacobian(q[:n], p[P.STERNUM_DISTANCE]), dtype=float).reshape(3, n)
    return pos, jac


def _check_full(sym, q, qd, frame, p, rng, force_cart: np.ndarray, tension: float = 0.0, what: str = ""):
    """Kernel vs symbolic free system plus J_s^T force_cart (sternum force [N])."""
    n = sym.ndof
    mm_e, rhs_e = _expected(sym, q, qd, frame, p, rng)
    _, jac = _sternum(sym, q, p)
    rhs_e = rhs_e + jac.T @ force_cart
    mm_k, rhs_k = _kernel(q, qd, frame, p, tension)
    _close(mm_k[:n, :n], mm_e, f"{what} mass matrix at q={q}, qd={qd}, frame={frame}")
    _close(rhs_k[:n], rhs_e, f"{what} rhs at q={q}, qd={qd}, frame={frame}")
    if n == 2:
        _check_inert_theta2(mm_k, rhs_k)


# --- free pendulum (restraints off) ------------------------------------------------
@pytest.mark.parametrize("model", ["single", "double"])
def test_symbolic_derivation_is_frame_invariant(symbolic, model):
    """Absolute yaw, hip position and inertial hip velocity drop out of the EoM."""
    sym = symbolic[model]
    p = _params(model, overrides=RESTRAINTS_OFF)
    rng = np.random.default_rng(11)
    for _ in range(5):
        q, qd, frame = _random_state(rng)
        a = _expected(sym, q, qd, frame, p, rng)
        b = _expected(sym, q, qd, frame, p, rng)  # a fresh nuisance draw
        for x, y in zip(a, b):
            np.testing.assert_allclose(x, y, rtol=1e-11, atol=1e-11 * np.max(np.abs(x)))


@pytest.mark.parametrize("model", ["single", "double"])
def test_free_pendulum_matches_lagrangian(symbolic, model):
    sym = symbolic[model]
    p = _params(model, overrides=RESTRAINTS_OFF)
    assert p[P.SEAT_ON] == 0.0 and p[P.ARMS_ON] == 0.0
    assert p[P.NDOF] == float(sym.ndof)
    if model == "double":
        # head rod hinged at T1: the head's first lever is the T1 distance
        assert p[P.HEAD_A] == p[P.T1_DISTANCE] and p[P.HEAD_MASS] > 0.0
    else:
        assert p[P.HEAD_MASS] == 0.0
    rng = np.random.default_rng(2024)
    for _ in range(N_STATES):
        q, qd, frame = _random_state(rng)
        _check_full(sym, q, qd, frame, p, rng, np.zeros(3), what=f"{model} free")


@pytest.mark.parametrize("model", ["single", "double"])
def test_each_excitation_separately(symbolic, model):
    """One excitation at a time, so a failure names the term (gravity, ax, ay, w, wd, qd)."""
    sym = symbolic[model]
    p = _params(model, overrides=RESTRAINTS_OFF)
    rng = np.random.default_rng(7)
    q = np.array([100.0, 80.0, 95.0]) * DEG
    zero = np.zeros(3)
    cases = {
        "ax": (zero, np.array([9.0, 0, 0, 0])),
        "ay": (zero, np.array([0, -7.0, 0, 0])),
        "yaw rate (centripetal)": (zero, np.array([0, 0, 0.8, 0])),
        "yaw acc (Euler)": (zero, np.array([0, 0, 0, 4.0])),
        "yaw rate x qd (Coriolis)": (np.array([1.5, -2.0, 2.5]), np.array([0, 0, 0.8, 0])),
        "qd (convective, damping)": (np.array([1.5, -2.0, 2.5]), np.zeros(4)),
        "gravity and springs": (zero, np.zeros(4)),
    }
    for name, (qd, frame) in cases.items():
        _check_full(sym, q, qd, frame, p, rng, np.zeros(3), what=f"{model} {name}")


# --- restraints ---------------------------------------------------------------------
def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("model", ["single", "double"])
def test_belt_tension_generalized_force(symbolic, model):
    sym = symbolic[model]
    p = _params(model, overrides={"seat.enabled": False})
    assert p[P.SEAT_ON] == 0.0
    dring = p[L.DRING]
    buckle = p[L.BUCKLE]
    rng = np.random.default_rng(99)
    for _ in range(N_STATES):
        q, qd, frame = _random_state(rng)
        tension = rng.uniform(10.0, 3000.0)
        ps, _ = _sternum(sym, q, p)
        force = tension * (_unit(dring - ps) + _unit(buckle - ps))
        _check_full(sym, q, qd, frame, p, rng, force, tension=tension, what=f"{model} belt T={tension:.1f}")


def _seat_normals(p: np.ndarray) -> list[np.ndarray]:
    """Inward normals of backrest and side wings, derived from the seat's geometry.

    Backrest: plane through the hip spanned by Y and the seat-back direction
    e0 = e(beta, pi/2). Wings: planes through the hip spanned by the backrest
    normal and e0 tilted sideways (towards +Y / -Y) by gamma. The inward side
    is the one holding the seat-back direction e0 itself.
    """
    beta, gam = p[P.SEAT_BETA], p[P.SEAT_GAMMA]
    y = np.array([0.0, 1.0, 0.0])
    e0 = np.array([math.cos(beta), 0.0, math.sin(beta)])
    n_b = np.array([math.sin(beta), 0.0, -math.cos(beta)])
    assert abs(n_b @ e0) < 1e-15 and abs(n_b @ y) < 1e-15
    normals = [n_b]
    for side in (1.0, -1.0):  # left wing (towards +Y), right wing
        tilted = math.cos(gam) * e0 + side * math.sin(gam) * y
        n = _unit(np.cross(n_b, tilted))
        # the inward side contains e0 (and the point hip + e0 lies on it)
        normals.append(n if n @ e0 > 0.0 else -n)
    return normals


def _seat_force_expected(p: np.ndarray, ps: np.ndarray, vs: np.ndarray) -> tuple[np.ndarray, list[bool]]:
    force = np.zeros(3)
    active = []
    for n in _seat_normals(p):
        s = n @ ps
        fn = max(0.0, -p[P.SEAT_K] * s - p[P.SEAT_C] * (n @ vs)) if s < 0.0 else 0.0
        force += fn * n
        active.append(fn > 0.0)
    return force, active


@pytest.mark.parametrize("model", ["single", "double"])
def test_seat_backrest_and_wings(symbolic, model):
    sym = symbolic[model]
    p = _params(model, overrides={"belt.enabled": False})
    assert p[P.SEAT_ON] == 1.0 and p[P.SEAT_K] > 0.0
    beta, gam = p[P.SEAT_BETA], p[P.SEAT_GAMMA]
    rng = np.random.default_rng(5)
    hits = np.zeros(3, dtype=int)
    clamped = 0  # intruding but moving out fast enough that the force would pull
    tried = 0
    while (hits.min() < 8 or clamped < 3) and tried < 4000:
        tried += 1
        q, qd, frame = _random_state(rng)
        # around the backrest and beyond the wing opening on either side
        q[0] = beta + rng.uniform(-6.0, 6.0) * DEG
        q[1] = math.pi / 2 + rng.uniform(-3.0, 3.0) * gam
        qd *= 0.3
        ps, jac = _sternum(sym, q, p)
        vs = jac @ qd[:sym.ndof]
        force, active = _seat_force_expected(p, ps, vs)
        intruding = any(n @ ps < 0.0 for n in _seat_normals(p))
        if not intruding:
            continue
        hits += np.array(active, dtype=int)
        clamped += int(not any(active))
        _check_full(sym, q, qd, frame, p, rng, force, what=f"{model} seat active={active}")
    assert hits.min() >= 8 and clamped >= 3, f"seat cases not covered: hits={hits}, clamped={clamped}"


def test_seat_backrest_hand_case(symbolic):
    """Sternum pushed 5 mm through the backrest at rest: force k*5mm along n_b."""
    sym = symbolic["single"]
    p = _params("single", overrides={"belt.enabled": False})
    beta, a_s = p[P.SEAT_BETA], p[P.STERNUM_DISTANCE]
    q = np.array([beta + math.asin(0.005 / a_s), math.pi / 2, math.pi / 2])
    qd = np.zeros(3)
    frame = np.zeros(4)
    _, rhs0 = _kernel(q, qd, frame, _params("single", overrides=RESTRAINTS_OFF))
    _, rhs1 = _kernel(q, qd, frame, p)
    n_b = np.array([math.sin(beta), 0.0, -math.cos(beta)])
    _, jac = _sternum(sym, q, p)
    expected = jac.T @ (p[P.SEAT_K] * 0.005 * n_b)
    # theta1 lever: the backrest pushes the trunk forward (theta1 decreases)
    assert expected[0] < 0.0
    _close((rhs1 - rhs0)[:2], expected, "backrest hand case")


def test_driver_arms_spring_damper(symbolic):
    for model in ("single", "double"):
        sym = symbolic[model]
        p = _params(model, occupant="driver", overrides=RESTRAINTS_OFF)
        assert p[P.ARMS_ON] == 1.0
        wheel = p[L.WHEEL]
        d0 = p[P.ARMS_D0]
        q_init = p[L.INIT_POSTURE].copy()
        ps_init, _ = _sternum(sym, q_init, p)
        assert d0 == pytest.approx(np.linalg.norm(ps_init - wheel), rel=1e-12)
        # a limit below the forces the random states reach, so both branches are checked
        p[P.ARMS_FMAX] = 150.0
        rng = np.random.default_rng(31)
        for _ in range(N_STATES):
            q, qd, frame = _random_state(rng)
            ps, jac = _sternum(sym, q, p)
            vs = jac @ qd[:sym.ndof]
            u = _unit(ps - wheel)
            d = np.linalg.norm(ps - wheel)
            magnitude = p[P.ARMS_K] * (d0 - d) - p[P.ARMS_C] * (u @ vs)
            force = float(np.clip(magnitude, -150.0, 150.0)) * u
            _check_full(sym, q, qd, frame, p, rng, force, what=f"{model} arms")


def test_torso_torque_limit_clips_the_linear_spring(symbolic):
    """Q_theta1 = -clip(k (theta1 - rest), -limit, limit) - c theta1_rate; the other coordinates unchanged."""
    for model in ("single", "double"):
        sym = symbolic[model]
        p = _params(model, overrides=RESTRAINTS_OFF)
        limited = p.copy()
        limited[P.TORSO_TORQUE_LIMIT] = 60.0  # below the spring torques the random states reach
        rng = np.random.default_rng(41)
        clipped = 0
        for _ in range(N_STATES):
            q, qd, frame = _random_state(rng)
            _, rhs_e = _expected(sym, q, qd, frame, p, rng)  # linear spring
            _, rhs_k = _kernel(q, qd, frame, limited)
            torque = p[P.K_THETA1] * (q[0] - p[P.REST_THETA1])
            expected = rhs_e.copy()
            expected[0] += torque - float(np.clip(torque, -60.0, 60.0))
            clipped += abs(torque) > 60.0
            _close(rhs_k[:sym.ndof], expected, f"{model} torque limit at q={q}")
        assert 0 < clipped < N_STATES  # both branches


# --- model options ------------------------------------------------------------------
TORSO_NECK = {"neck.reference": "torso"}
VEHICLE_NECK = {"neck.reference": "vehicle"}


def test_torso_relative_neck_matches_lagrangian(symbolic):
    """The neck spring-damper on the hinge angle theta2 - theta1, derived from its potential."""
    sym = symbolic["double-torso"]
    p = _params("double", overrides={**RESTRAINTS_OFF, **TORSO_NECK})
    assert p[P.NECK_TORSO] == 1.0 and p[P.K_THETA2] > 0.0 and p[P.C_THETA2] > 0.0
    rng = np.random.default_rng(77)
    for _ in range(N_STATES):
        q, qd, frame = _random_state(rng)
        _check_full(sym, q, qd, frame, p, rng, np.zeros(3), what="double torso-neck free")
    # and the option does change the equations: the vehicle-relative derivation disagrees
    q, qd, frame = _random_state(rng)
    _, rhs_vehicle = _expected(symbolic["double"], q, qd, frame, p, rng)
    _, rhs_kernel = _kernel(q, qd, frame, p)
    assert np.max(np.abs(rhs_kernel - rhs_vehicle)) > 1.0  # N m


@pytest.mark.parametrize("variant", ["single", "double", "double-torso"])
def test_posture_stiffness_is_the_hessian_of_the_potentials(symbolic, variant):
    """model.posture_stiffness against d2V/dq2 of the symbolic gravity and spring potentials."""
    sym = symbolic[variant]
    model = variant.split("-")[0]
    cfg = load_model_config(model=model, overrides=TORSO_NECK if variant.endswith("torso") else VEHICLE_NECK)
    p = pack(cfg)
    n = sym.ndof
    q0 = p[L.REST_POSTURE][:n]
    args = (q0, _sym_params(sym, p))
    stiffness = posture_stiffness(cfg)
    gravity = -np.array(sym.gravity_hessian(*args), dtype=float)
    springs = np.array(sym.spring_hessian(*args), dtype=float)
    _close(stiffness.gravity[:n, :n], gravity, f"{variant} gravity stiffness")
    _close(stiffness.springs[:n, :n], springs, f"{variant} spring stiffness")
    assert stiffness.active == tuple(range(n))
    # gravity destabilises every coordinate about a seated posture
    assert np.all(np.diag(gravity) > 0.0)
    expected_margin = np.linalg.eigvalsh(springs - gravity).min()
    assert stiffness.margin == pytest.approx(expected_margin, rel=1e-9)


@pytest.mark.parametrize("sensing", ["per_component", "resultant"])
def test_retractor_lock_reads_the_acceleration_as_configured(sensing):
    """Lock decision at rest (no pay-out) for random hip accelerations, against the rule as written.

    per_component: braking deceleration -ax or lateral |ay| beyond the limit;
    resultant: the horizontal acceleration's magnitude beyond the limit.
    """
    cfg = load_model_config(overrides={"belt.lock_sensing": sensing})
    p = pack(cfg)
    limit = cfg.belt.lock_acceleration
    x = np.zeros(L.N_STATE)
    x[L.Q_STATE] = p[L.REST_POSTURE]
    rng = np.random.default_rng(3)
    decided = {True: 0, False: 0}
    disagree = 0  # cases where the two readings differ
    for _ in range(400):
        ax, ay = rng.uniform(-1.6 * limit, 1.6 * limit, 2)
        aux = np.zeros(L.N_AUX)
        aux[L.Aux.ERR_ON] = aux[L.Aux.ERR_OFF] = math.nan
        _integration.update_retractor(x, 0.0, 1e-3, (ax, ay, 0.0, 0.0), p, aux)
        per_component = -ax > limit or abs(ay) > limit
        resultant = math.hypot(ax, ay) > limit
        expected = resultant if sensing == "resultant" else per_component
        assert bool(aux[L.Aux.LOCKED]) == expected, (ax, ay)
        decided[expected] += 1
        disagree += per_component != resultant
    assert min(decided.values()) > 50 and disagree > 50
