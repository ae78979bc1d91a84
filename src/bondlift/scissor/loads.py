"""Structural loads of a lift run: link internal forces and pin-force envelopes.

From the time series of a run (pin-force columns, link angle, platform height, velocity
and acceleration) and the lift description, :func:`lift_loads` returns for every link
the axial force, shear force and bending moment along it at every output time, the
largest bending moment of the move (when, at which platform height, where along the
link), and for every pin the largest resultant force.

Each link is cut at stations u along its axis, measured from its centre towards its top
end (``B``, u = +L/2; the bottom end ``A`` is at u = -L/2). At a station the **A side**
is the part between the bottom end and the cut. The loads on it are the pin forces of the
joints on it (the model's, :func:`~bondlift.scissor.model.joint_connections`), the link's
weight and, with ``inertia=True``, its d'Alembert inertial load, the last two as line
loads of a uniform link (mass m / L per metre). The internal loads are what the other
side exerts on the A side at the cut:

- axial force N (N): along the link axis e (bottom to top), positive in **tension**;
- shear force V (N): along the link's normal n (e turned 90 deg counter-clockwise),
  positive when the other side pushes the A side along -n, the usual beam convention
  in which dM/du = V;
- bending moment M (N m): counter-clockwise positive on the A side (sagging positive for
  a link drawn bottom end left).

A pin exactly at a station counts on the A side (so the centre station carries the
cross pin's force in N and V), except at the top end, whose station shows the top pin's
force as carried by the link. M is zero at both ends.

Assumptions: the links are rigid, straight and of uniform mass along the axis (their
weight and inertia as line loads; a lift file's own ``link.inertia`` other than
m L^2 / 12 then leaves a small moment imbalance under angular acceleration, reported as
``imbalance``). All links of a lift move with the one ``link_angle`` series, exact with
ideal pins; with parasitic pins the links' own angles differ from it by the pin
compliance only. Inertial loads follow from the series by the lift kinematics
(paper-notes s. 2): theta' from the platform velocity, theta'' from the platform
acceleration.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from bondlift.errors import ModelError
from bondlift.scissor.joints import JOINT_AXES, joint_connections
from bondlift.units import STANDARD_GRAVITY


@dataclass(frozen=True)
class Extreme:
    """The largest magnitude of a load over a move.

    Attributes
    ----------
    magnitude
        max |value| (N or N m).
    value
        The signed value there (N or N m; for a pin, the resultant, >= 0).
    time
        When (s).
    platform_height
        The platform height then (m).
    position
        Where along the link (m from its centre towards its top end), for link loads.
    """

    magnitude: float
    value: float
    time: float
    platform_height: float
    position: float | None = None


@dataclass(frozen=True, eq=False)
class LinkLoads:
    """Internal loads of one link along a move (arrays; lists in :meth:`LiftLoads.as_dict`).

    Attributes
    ----------
    link
        ``A<i>`` or ``B<i>``.
    stations
        Cut positions u (m from the centre towards the top end), shape (stations,).
    axial_force, shear_force, bending_moment
        Shape (times, stations): N (N, tension positive), V (N), M (N m); see the module.
    max_bending_moment, max_axial_force, max_shear_force
        Their largest magnitudes over the move and stations.
    imbalance
        Largest out-of-balance force of the link's free body (N) relative to its largest
        pin force: 0 up to round-off for a consistent series.
    """

    link: str
    stations: np.ndarray
    axial_force: np.ndarray
    shear_force: np.ndarray
    bending_moment: np.ndarray
    max_bending_moment: Extreme
    max_axial_force: Extreme
    max_shear_force: Extreme
    imbalance: float


@dataclass(frozen=True)
class PinEnvelope:
    """The resultant force of one joint over a move.

    Attributes
    ----------
    joint
        Joint name (``pin_force_<joint>_x``/``_y`` columns).
    max_force
        The largest resultant |F| (N): when and at which platform height.
    """

    joint: str
    max_force: Extreme


@dataclass(frozen=True)
class LiftLoads:
    """Structural loads of a lift run (JSON-ready through :meth:`as_dict`).

    Attributes
    ----------
    links
        Link name to :class:`LinkLoads`.
    pins
        Joint name to :class:`PinEnvelope`.
    max_bending_moment
        The largest bending moment of all links, and the link (``link``) it is in.
    inertia
        Whether the links' inertial loads are included (else quasi-static).
    """

    links: dict[str, LinkLoads]
    pins: dict[str, PinEnvelope]
    max_bending_moment: dict
    inertia: bool

    def as_dict(self, distributions: bool = True) -> dict:
        """Plain dict (lists and floats); without the per-station ``distributions``,
        only the extremes (a summary). The arrays become lists only here."""
        # only the small records are copied (asdict would deep-copy every distribution)
        arrays = ("stations", "axial_force", "shear_force", "bending_moment")
        records = ("max_bending_moment", "max_axial_force", "max_shear_force")
        links = {name: {"link": loads.link,
                        **({key: getattr(loads, key).tolist() for key in arrays}
                           if distributions else {}),
                        **{key: asdict(getattr(loads, key)) for key in records},
                        "imbalance": loads.imbalance}
                 for name, loads in self.links.items()}
        pins = {name: {"joint": pin.joint, "max_force": asdict(pin.max_force)}
                for name, pin in self.pins.items()}
        return {"links": links, "pins": pins,
                "max_bending_moment": dict(self.max_bending_moment), "inertia": self.inertia}


@dataclass(frozen=True)
class InternalLoads:
    """Internal loads of one link (arrays ``[time, station]``; see the module)."""

    stations: np.ndarray
    axial_force: np.ndarray
    shear_force: np.ndarray
    bending_moment: np.ndarray
    imbalance: np.ndarray


def link_internal_loads(length: float, mass: float, angle: np.ndarray | float,
                        point_loads: Sequence[tuple[float, np.ndarray, np.ndarray]],
                        stations: Sequence[float] | np.ndarray,
                        gravity: float = STANDARD_GRAVITY,
                        centre_acceleration: tuple = (0.0, 0.0),
                        angular_velocity: np.ndarray | float = 0.0,
                        angular_acceleration: np.ndarray | float = 0.0) -> InternalLoads:
    """Axial force, shear force and bending moment along one uniform link.

    Parameters
    ----------
    length, mass
        L (m) and m (kg), the mass spread uniformly along the axis.
    angle
        Angle phi (rad, counter-clockwise from +x) of the axis from the bottom end (``A``,
        a = -L/2) to the top end (``B``, a = +L/2), one per time.
    point_loads
        ``(a, fx, fy)``: a force (N, global x and y, on the link) at a along the axis (m
        from the centre), one value per time.
    stations
        Cut positions u (m from the centre), in [-L/2, L/2].
    gravity
        g (m/s^2), in -y.
    centre_acceleration
        (a_Gx, a_Gy) of the centre (m/s^2) per time; zero for quasi-static loads.
    angular_velocity, angular_acceleration
        omega (rad/s) and alpha (rad/s^2) of the link per time.

    Returns
    -------
    InternalLoads
        ``axial_force`` (N, tension positive), ``shear_force`` (N) and
        ``bending_moment`` (N m) as ``[time, station]``, and ``imbalance`` per time: the
        norm of the link's out-of-balance force (N) and moment over L/2 (N), zero for
        loads in (dynamic) equilibrium.
    """
    L, m = float(length), float(mass)
    if not L > 0 or m < 0:
        raise ModelError(f"need a positive length and a non-negative mass, got L = {L!r} m, "
                         f"m = {m!r} kg", "link loads")
    u = np.asarray(stations, float)
    half = L / 2
    if np.any(np.abs(u) > half * (1 + 1e-12)):
        raise ModelError(f"stations must lie in [-L/2, L/2] = [{-half:g}, {half:g}] m",
                         "link loads: stations")
    phi = np.atleast_1d(np.asarray(angle, float))
    count = len(phi)

    def per_time(value):
        return np.broadcast_to(np.asarray(value, float), (count,))

    e = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    normal = np.stack([-e[:, 1], e[:, 0]], axis=1)
    mu = m / L
    # d'Alembert line load per metre at v along the axis: mu (g - a_G - alpha k x r + w^2 r)
    line = mu * np.stack([-per_time(centre_acceleration[0]),
                          -gravity - per_time(centre_acceleration[1])], axis=1)
    omega, alpha = per_time(angular_velocity), per_time(angular_acceleration)
    c0_e, c1_e = np.einsum("ti,ti->t", line, e), mu * omega**2
    c0_n, c1_n = np.einsum("ti,ti->t", line, normal), -mu * alpha
    start = -half
    span = u - start
    first = (u**2 - start**2) / 2  # integral of v over [start, u]
    # integral of (v - u) (c0 + c1 v) dv over [start, u], term by term
    lever0 = -span**2 / 2
    lever1 = u**3 / 3 - u**3 / 2 - start**3 / 3 + u * start**2 / 2
    # the whole link: distributed resultant at the centre (its moment about G vanishes
    # for the constant part and is c1_n L^3 / 12 for the linear part)
    total_e = c0_e * L
    total_n = c0_n * L
    total_moment = c1_n * L**3 / 12
    # each load per time (columns) times its weight at each station (rows): the line
    # load's two terms, then every pin on the A side of a station (and its lever arm)
    along_loads, across_loads = [c0_e, c1_e], [c0_n, c1_n]
    weights, levers = [span, first], [lever0, lever1]
    if len(point_loads):
        a = np.array([float(position) for position, _, _ in point_loads])
        fx = np.stack([per_time(value) for _, value, _ in point_loads], axis=1)
        fy = np.stack([per_time(value) for _, _, value in point_loads], axis=1)
        f_e = fx * e[:, :1] + fy * e[:, 1:]
        f_n = fx * normal[:, :1] + fy * normal[:, 1:]
        on_a_side = ((a[:, None] <= u[None, :]) & (a[:, None] < half)).astype(float)
        along_loads += list(f_e.T)
        across_loads += list(f_n.T)
        weights += list(on_a_side)
        levers += list((a[:, None] - u[None, :]) * on_a_side)
        total_e, total_n = total_e + f_e.sum(axis=1), total_n + f_n.sum(axis=1)
        total_moment = total_moment + f_n @ a
    weight = np.stack(weights)
    across_matrix = np.stack(across_loads, axis=1)
    axial = np.stack(along_loads, axis=1) @ -weight  # the other side's pull: tension
    shear = across_matrix @ weight
    bending = across_matrix @ -np.stack(levers)
    imbalance = np.sqrt(total_e**2 + total_n**2 + (total_moment / half) ** 2)
    return InternalLoads(u, axial, shear, bending, imbalance)


def _extreme(values: np.ndarray, time: np.ndarray, height: np.ndarray,
             stations: np.ndarray | None = None) -> Extreme:
    magnitude = np.abs(values)
    flat = int(np.argmax(magnitude))  # the first NaN or inf if there is one
    if not np.isfinite(magnitude.flat[flat]):
        if not np.isfinite(magnitude).any():
            return Extreme(float("nan"), float("nan"), float("nan"), float("nan"))
        flat = int(np.nanargmax(magnitude))
    index = np.unravel_index(flat, magnitude.shape)
    row = index[0]
    position = float(stations[index[1]]) if stations is not None else None
    return Extreme(float(magnitude[index]), float(values[index]), float(time[row]),
                   float(height[row]), position)


def _lift_rates(series: Mapping[str, np.ndarray], stages: int, length: float,
                theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """theta' and theta'' from the platform's velocity and acceleration (paper-notes s. 2):
    dH/dt = n L cos(theta) theta', d2H/dt2 = n L (cos theta theta'' - sin theta theta'^2)."""
    top = stages * length
    rate = np.asarray(series["platform_velocity"], float) / (top * np.cos(theta))
    acceleration = (np.asarray(series["platform_acceleration"], float) / top
                    + np.sin(theta) * rate**2) / np.cos(theta)
    return rate, acceleration


def _point_loads(series: Mapping[str, np.ndarray], stages: int, length: float,
                 count: int) -> dict[str, list]:
    """Link name to its (a, fx, fy) pin loads, from the pin-force columns."""
    along = {"A": -length / 2, "C": 0.0, "B": length / 2}
    loads: dict[str, list] = {f"{side}{i}": [] for i in range(1, stages + 1) for side in "AB"}
    zero = np.zeros(count)
    for joint, first, second in joint_connections(stages):
        axes = JOINT_AXES.get(joint, "xy")
        components = []
        for axis in "xy":
            column = f"pin_force_{joint}_{axis}"
            if axis not in axes:
                components.append(zero)
                continue
            if column not in series:
                raise ModelError("the series has no such pin-force column; run the lift "
                                 "with its pin forces (columns=None)", column)
            components.append(np.asarray(series[column], float))
        for port, sign in ((first, -1.0), (second, 1.0)):
            body, _, point = port.partition(".")
            if body in loads:
                loads[body].append((along[point], sign * components[0],
                                    sign * components[1]))
    return loads


def lift_loads(series: Mapping[str, np.ndarray], spec, *, stations: int = 21,
               inertia: bool = True) -> LiftLoads:
    """Link internal loads and pin-force envelopes of a lift run.

    Parameters
    ----------
    series
        A run's time series (:attr:`~bondlift.scissor.simulation.LiftRun.series`):
        ``time`` (s), ``link_angle`` (rad), ``platform_height`` (m), every
        ``pin_force_<joint>_<axis>`` (N, on the joint's second body) and, for
        ``inertia``, ``platform_velocity`` (m/s) and ``platform_acceleration`` (m/s^2).
    spec
        The lift (:class:`~bondlift.scissor.spec.LiftSpec`): stages, link length and
        mass, gravity.
    stations
        Number of equally spaced cuts along each link, ends included (odd, so that the
        cross pin at the centre is one).
    inertia
        Include the links' inertial loads (from the lift kinematics); ``False`` for
        quasi-static loads (weight and pin forces only).

    Returns
    -------
    LiftLoads
        See the module for the sign conventions.

    Raises
    ------
    ModelError
        A pin-force column or a kinematic column is missing, or ``stations`` is not an
        odd number >= 3.
    """
    if int(stations) != stations or stations < 3 or stations % 2 == 0:
        raise ModelError(f"must be an odd whole number >= 3 (the centre is a station), got "
                         f"{stations!r}", "stations")
    n, L = int(spec.stages), float(spec.link.length)
    for column in ("time", "link_angle", "platform_height") + (
            ("platform_velocity", "platform_acceleration") if inertia else ()):
        if column not in series:
            raise ModelError("the series has no such column (needed for the link loads)",
                             column)
    time = np.asarray(series["time"], float)
    theta = np.asarray(series["link_angle"], float)
    height = np.asarray(series["platform_height"], float)
    zero = np.zeros(len(time))
    rate, acceleration = _lift_rates(series, n, L, theta) if inertia else (zero, zero)
    cuts = np.linspace(-L / 2, L / 2, int(stations))
    point_loads = _point_loads(series, n, L, len(time))
    links: dict[str, LinkLoads] = {}
    for i in range(1, n + 1):
        # both links of stage i share their centre (s/2, (i - 1/2) L sin theta)
        centre = (-(L / 2) * (np.cos(theta) * rate**2 + np.sin(theta) * acceleration),
                  (i - 0.5) * L * (np.cos(theta) * acceleration - np.sin(theta) * rate**2))
        for side, angle, sign in (("A", theta, 1.0), ("B", np.pi - theta, -1.0)):
            name = f"{side}{i}"
            loads = link_internal_loads(L, spec.link.mass, angle, point_loads[name], cuts,
                                        spec.gravity, centre, sign * rate, sign * acceleration)
            largest = max((np.nanmax(np.hypot(fx, fy)) for _, fx, fy in point_loads[name]),
                          default=1.0)
            links[name] = LinkLoads(
                name, cuts, loads.axial_force, loads.shear_force, loads.bending_moment,
                _extreme(loads.bending_moment, time, height, cuts),
                _extreme(loads.axial_force, time, height, cuts),
                _extreme(loads.shear_force, time, height, cuts),
                float(np.nanmax(loads.imbalance) / largest) if largest > 0 else 0.0)
    pins = {}
    for joint, _, _ in joint_connections(n):
        axes = JOINT_AXES.get(joint, "xy")
        parts = [np.asarray(series[f"pin_force_{joint}_{axis}"], float) for axis in axes]
        resultant = np.hypot(*parts) if len(parts) == 2 else np.abs(parts[0])
        pins[joint] = PinEnvelope(joint, _extreme(resultant, time, height))
    worst = max(links.values(), key=lambda link: link.max_bending_moment.magnitude)
    overall = {"link": worst.link, **asdict(worst.max_bending_moment)}
    return LiftLoads(links, pins, overall, bool(inertia))
