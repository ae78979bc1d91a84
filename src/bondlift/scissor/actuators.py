"""Where a linear actuator acts on a lift: attachment points, stroke and statics.

A linear actuator (hydraulic cylinder, electric screw jack, a prescribed force) acts
along the line between two attachment points, in the canonical frame of
``shared/docs/paper-notes.md`` (x along the base away from the fixed pin, z up, the
fixed pin at the origin):

- ``{ground: [x, z]}``: a point fixed to the base;
- ``{slider: [dx, dz]}``: carried by the base slider (from the slider pin at (s, 0));
- ``{link: A<i>|B<i>, at: a, offset: d}``: the point a fraction ``a`` of the way along
  link ``A<i>`` (or ``B<i>``) from its lower end, ``d`` metres off the link's axis to
  its left (A_i runs from (0, (i-1) h) to (s, i h), B_i from (s, (i-1) h) to (0, i h));
- ``{platform: [x, dz]}``: fixed to the (level) platform, x from the top pin.

Everything here is a function of the lift angle theta alone (one degree of freedom):
:func:`actuator_length` and its rate ``dl/dtheta`` give the actuator's kinematics, and
virtual work gives the static actuator force, ``F = V'(theta) / l'(theta)`` (positive
pushes the ends apart): where ``l'`` vanishes inside the height range the actuator
has a dead point and the force grows without bound, refused by :func:`check_placement`.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from bondlift.errors import ModelError
from bondlift.units import to_si

KINDS = ("ground", "slider", "link", "platform")
DEAD_POINT_RATIO = 1e-3  # |dl/dH| below this fraction of its largest value is a dead point


@dataclass(frozen=True)
class Attachment:
    """One end of a linear actuator.

    Attributes
    ----------
    kind
        ``"ground"``, ``"slider"``, ``"link"`` or ``"platform"``.
    x, z
        Coordinates (m): absolute for ``ground``, from the slider pin for ``slider``,
        from the top pin for ``platform`` (z above the platform's pin line).
    link
        ``"A<i>"`` or ``"B<i>"`` for ``kind == "link"``.
    at
        Fraction of the link from its lower end (0 to 1), for ``kind == "link"``.
    offset
        Distance off the link's axis to its left (m), for ``kind == "link"``.
    """

    kind: str
    x: float = 0.0
    z: float = 0.0
    link: str | None = None
    at: float = 0.0
    offset: float = 0.0

    def position(self, stages: int, length: float, theta: np.ndarray | float,
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(x, z, dx/dtheta, dz/dtheta)`` of the point (m, m/rad) at lift angle ``theta``."""
        theta = np.asarray(theta, float)
        s, h = length * np.cos(theta), length * np.sin(theta)
        ds, dh = -length * np.sin(theta), length * np.cos(theta)
        zero = np.zeros_like(theta)
        if self.kind == "ground":
            return zero + self.x, zero + self.z, zero, zero
        if self.kind == "slider":
            return s + self.x, zero + self.z, ds, zero
        if self.kind == "platform":
            return zero + self.x, stages * h + self.z, zero, stages * dh
        assert self.link is not None  # a link attachment names its link
        side, stage = self.link[0], int(self.link[1:])
        a, d = self.at, self.offset
        level = stage - 1 + a
        if side == "A":  # from (0, (i-1) h) to (s, i h); left normal (-sin, cos)
            x, z = a * s - d * np.sin(theta), level * h + d * np.cos(theta)
            dx, dz = a * ds - d * np.cos(theta), level * dh - d * np.sin(theta)
        else:  # B: from (s, (i-1) h) to (0, i h); direction (-cos, sin), left (-sin, -cos)
            x, z = (1 - a) * s - d * np.sin(theta), level * h - d * np.cos(theta)
            dx, dz = (1 - a) * ds - d * np.cos(theta), level * dh + d * np.sin(theta)
        return x, z, dx, dz


@dataclass(frozen=True)
class Placement:
    """A linear actuator between two attachment points (``start`` to ``end``)."""

    start: Attachment
    end: Attachment


def attachment_from_dict(data: Any, where: str, stages: int) -> Attachment:
    """An :class:`Attachment` from its lift-file mapping (``{ground: [1.5 m, 0.15 m]}``...).

    Parameters
    ----------
    data
        The mapping: one of ``ground``, ``slider``, ``platform`` with ``[x, z]`` (m), or
        ``link`` with ``at`` (fraction) and ``offset`` (m).
    where
        Its key path, for messages.
    stages
        The lift's number of stages (links A1..An, B1..Bn).

    Raises
    ------
    ModelError
        Not a one-key mapping of a known kind, a link that the lift does not have, ``at``
        outside [0, 1], a coordinate that is not a length.
    """
    if not isinstance(data, Mapping) or not data:
        raise ModelError("must be a mapping such as {ground: [1.5 m, 0.15 m]} or "
                         "{link: A1, at: 0.5}", where)
    kinds = [k for k in data if k in KINDS]
    if len(kinds) != 1:
        raise ModelError(f"name exactly one of {', '.join(KINDS)}, got "
                         f"{', '.join(map(str, data)) or 'nothing'}", where)
    kind = kinds[0]
    if kind == "link":
        extra = set(data) - {"link", "at", "offset"}
        if extra:
            raise ModelError(f"unknown key {sorted(extra)[0]!r}; a link point takes link, at "
                             "and offset", where)
        link = str(data.get("link"))
        match = re.fullmatch(r"([AB])([1-9]\d*)", link)
        if match is None or int(match.group(2)) > stages:
            raise ModelError(f"no link {link!r} in a {stages}-stage lift (links A1..A{stages}, "
                             f"B1..B{stages})" if stages < 10**5 else
                             f"no link {link!r}: links are A<i> and B<i>", f"{where}.link")
        at = float(to_si(data.get("at", 0.5), f"{where}.at", "dimensionless"))
        if not 0.0 <= at <= 1.0:
            raise ModelError(f"must be a fraction of the link from 0 (its lower end) to 1, "
                             f"got {at:g}", f"{where}.at")
        offset = float(to_si(data.get("offset", 0.0), f"{where}.offset", "m"))
        return Attachment("link", link=link, at=at, offset=offset)
    if set(data) != {kind}:
        raise ModelError(f"a {kind} point is {{{kind}: [x, z]}} alone", where)
    coordinates = data[kind]
    if not isinstance(coordinates, list | tuple) or len(coordinates) != 2:
        raise ModelError(f"must be two coordinates [x, z] in m, got {str(coordinates)[:40]!r}",
                         f"{where}.{kind}")
    x, z = (float(to_si(c, f"{where}.{kind}", "m")) for c in coordinates)
    return Attachment(kind, x, z)


def actuator_length(placement: Placement, stages: int, length: float,
                    theta: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Actuator length l (m) and ``dl/dtheta`` (m/rad) at lift angle ``theta`` (rad).

    Parameters
    ----------
    placement
        The actuator line.
    stages, length
        n and the link length L (m).
    theta
        Lift angle(s) (rad).
    """
    x0, z0, dx0, dz0 = placement.start.position(stages, length, theta)
    x1, z1, dx1, dz1 = placement.end.position(stages, length, theta)
    ex, ez = x1 - x0, z1 - z0
    span = np.hypot(ex, ez)
    rate = (ex * (dx1 - dx0) + ez * (dz1 - dz0)) / np.where(span > 0, span, np.nan)
    return span, rate


def potential_rate(stages: int, length: float, link_mass: float, platform_mass: float,
                   gravity: float, theta: np.ndarray | float) -> np.ndarray:
    """``dV/dtheta`` (N m/rad) of the lift's weight, ``g L cos(theta) (M_p n + m n^2)``.

    The platform and payload at height ``n L sin(theta)``, 2n links with their centres at
    ``(i - 1/2) L sin(theta)``.

    Parameters
    ----------
    stages, length, link_mass, platform_mass, gravity
        n, L (m), m (kg), M_p (kg), g (m/s^2).
    theta
        Lift angle(s) (rad).
    """
    n = int(stages)
    return gravity * length * np.cos(theta) * (platform_mass * n + link_mass * n * n)


def static_actuator_force(placement: Placement, stages: int, length: float,
                          link_mass: float, platform_mass: float, gravity: float,
                          theta: np.ndarray | float) -> np.ndarray:
    """The actuator force (N, positive pushing the ends apart) that holds the lift still.

    Virtual work: ``F dl = dV``, so ``F = V'(theta) / l'(theta)``; infinite at a dead
    point (``l' = 0``).

    Parameters
    ----------
    placement
        The actuator line.
    stages, length, link_mass, platform_mass, gravity
        n, L (m), m (kg), M_p (kg), g (m/s^2).
    theta
        Lift angle(s) (rad).
    """
    _, rate = actuator_length(placement, stages, length, theta)
    return potential_rate(stages, length, link_mass, platform_mass, gravity, theta) / rate


def check_placement(placement: Placement, stages: int, length: float, low: float,
                    high: float, *, where: str = "scissor_lift.drive",
                    stroke: tuple[float, float] | None = None, pushes_only: bool = False,
                    samples: int = 401) -> None:
    """Refuse a placement that cannot lift the platform between two heights.

    Checked at ``samples`` heights from ``low`` to ``high``, in this order:

    1. *coincident ends*: the two points closer than 1 micrometre;
    2. *a dead point*: ``dl/dH`` changes sign or falls below :data:`DEAD_POINT_RATIO` of
       its largest magnitude (the static force ``V'/l'`` infinite there). The message
       says which: at a least length the *ends cross* (the moving end passes beside or
       through the other, the line swinging over, with the angle it turns through); at a
       greatest length the line is stretched through its dead centre;
    3. *ends on the wrong side* (``pushes_only``): ``dl/dH < 0``, the actuator shortens as
       the platform rises. The static force ``F = V'(theta)/l'(theta)`` has the sign of
       ``l'`` (``V' > 0`` for 0 < theta < 90 deg), so such an actuator must *pull* to
       hold the lift and pushing lowers it: the line passes on the wrong side of the
       pin it turns the lift about. A cylinder only pushes;
    4. *the stroke*: the lengths needed outside ``stroke``.

    Parameters
    ----------
    placement
        The actuator line.
    stages, length
        n and the link length L (m).
    low, high
        The platform heights the scenario visits (m).
    where
        The key path of the drive, for messages.
    stroke
        ``(closed_length, closed_length + stroke)`` of a cylinder (m), if it has one.
    pushes_only
        The actuator can only push its ends apart (a hydraulic cylinder, its pump on the
        cap side): refuse a placement whose static force would be a pull.
    samples
        Heights checked between ``low`` and ``high``.

    Raises
    ------
    ModelError
        Coincident ends; a dead point inside the range (``dl/dH`` changes sign or
        vanishes: the force is infinite there; crossing ends are one); ends on the wrong
        side; each with the heights concerned; lengths outside the stroke, with the lengths needed
        and the heights the stroke reaches.
    """
    heights = np.linspace(low, high, samples)
    theta = np.arcsin(heights / (stages * length))
    span, rate = actuator_length(placement, stages, length, theta)
    if np.any(span < 1e-6):
        bad = heights[span < 1e-6]
        raise ModelError(f"the actuator's ends coincide at H = {bad[0]:.3g} m: give two "
                         "distinct attachment points", where)
    per_height = rate / (stages * length * np.cos(theta))  # dl/dH
    scale = np.max(np.abs(per_height))
    dead = np.abs(per_height) < DEAD_POINT_RATIO * scale
    flips = np.nonzero(np.sign(per_height[1:]) != np.sign(per_height[:-1]))[0]
    if dead.any() or len(flips):
        index = int(flips[0]) if len(flips) else int(np.argmax(dead))
        kind = _dead_point_kind(placement, stages, length, heights, theta, per_height, index)
        at = heights[index]
        if len(flips):  # where dl/dH crosses zero between the two samples
            a, b = per_height[index], per_height[index + 1]
            at = at + (heights[index + 1] - at) * a / (a - b)
        raise ModelError(f"the actuator has a dead point at H = {at:.3g} m (its "
                         f"length is stationary there, dl/dH = 0, and the force it needs "
                         f"infinite{kind}), inside the heights {low:.3g}-{high:.3g} m: move "
                         "an attachment point", where)
    if pushes_only and per_height[0] < 0:
        raise ModelError(f"the actuator's ends are on the wrong side: it shortens as the "
                         f"platform rises (dl/dH = {per_height[0]:.3g} at H = {low:.3g} m, "
                         f"{per_height[-1]:.3g} at H = {high:.3g} m), so it would have to "
                         f"pull to hold the lift ({_force_range(placement, stages, length, theta)}"
                         ") and pushing lowers it; a cylinder only pushes: move 'from' or "
                         "'to' to the other side of the pin the link turns about, so that "
                         "the cylinder extends while the platform rises", where)
    if stroke is not None:
        shortest, longest = stroke
        needed = (float(span.min()), float(span.max()))
        if needed[0] < shortest - 1e-9 or needed[1] > longest + 1e-9:
            inside = heights[(span >= shortest) & (span <= longest)]
            reach = (f"it reaches H = {inside.min():.3g}-{inside.max():.3g} m" if len(inside)
                     else "it reaches none of them")
            raise ModelError(f"the cylinder's stroke gives lengths {shortest:.3g}-"
                             f"{longest:.3g} m but H = {low:.3g}-{high:.3g} m needs "
                             f"{needed[0]:.3g}-{needed[1]:.3g} m ({reach}): change stroke, "
                             "closed_length or the attachment points", f"{where}.cylinder.stroke")


def _dead_point_kind(placement: Placement, stages: int, length: float, heights: np.ndarray,
                     theta: np.ndarray, per_height: np.ndarray, index: int) -> str:
    """What happens at a dead point (sample ``index``), as message text: the ends crossing
    (a least length) or the line stretched through its dead centre (a greatest length)."""
    x0, z0, _, _ = placement.start.position(stages, length, theta)
    x1, z1, _, _ = placement.end.position(stages, length, theta)
    angle = np.unwrap(np.arctan2(z1 - z0, x1 - x0))
    turned = float(np.degrees(angle.max() - angle.min()))
    before = per_height[max(index - 1, 0)]
    after = per_height[min(index + 2, len(per_height) - 1)]
    if before < 0 <= after or (before <= 0 < after):
        return (f"; its length is least there: the ends cross, the moving end passing the "
                f"other (the line turns through {turned:.0f} deg between H = "
                f"{heights[0]:.3g} and {heights[-1]:.3g} m)")
    if before > 0 >= after or (before >= 0 > after):
        return ("; its length is greatest there: the line is stretched through its dead "
                "centre (in line with the link it acts on)")
    return ""


def _force_range(placement: Placement, stages: int, length: float, theta: np.ndarray) -> str:
    """The static force over the range per unit platform weight, as message text."""
    force = static_actuator_force(placement, stages, length, 0.0, 1.0, 1.0, theta)
    return (f"{force.min():.3g} to {force.max():.3g} times the platform's weight, "
            "negative: a pull")


# ------------------------------------------------------------------ in the bond graph
def _point_expressions(attachment: Attachment, stages: int) -> tuple[str, str, str | None,
                                                                     str, str]:
    """Expressions of an attachment point in the lift's bond graph: ``(x, z, body,
    r_x, r_z)``, the point and its offset from the body's centre (the body's velocity
    ports ``G_x``, ``G_y``, ``w``), from the bodies' own poses (both formulations)."""
    kind = attachment.kind
    if kind == "ground":
        return repr(attachment.x), repr(attachment.z), None, "0", "0"
    if kind == "slider":
        return (f"(slider.position + {attachment.x!r})", repr(attachment.z), "slider", "0",
                "0")
    if kind == "platform":
        # platform frame: centred on its centre of mass, platform_load_position from the
        # top pin; x measured from the top pin
        along, up = f"({attachment.x!r} - platform_load_position)", repr(attachment.z)
        rx = f"({along}*cos(platform.theta) - {up}*sin(platform.theta))"
        rz = f"({along}*sin(platform.theta) + {up}*cos(platform.theta))"
        return f"(platform.x + {rx})", f"(platform.y + {rz})", "platform", rx, rz
    body = attachment.link
    along, off = f"({attachment.at!r} - 0.5)*length", repr(attachment.offset)
    rx = f"({along}*cos({body}.theta) - {off}*sin({body}.theta))"
    rz = f"({along}*sin({body}.theta) + {off}*cos({body}.theta))"
    return f"({body}.x + {rx})", f"({body}.y + {rz})", body, rx, rz


def add_linear_actuator(lift: Any, placement: Placement, stages: int,
                        name: str = "actuator") -> str:
    """Add the actuator line between ``placement``'s points to a lift's bond graph.

    The line is a 0-junction ``<name>.line`` whose effort is the actuator force F (N,
    positive pushing the ends apart) and whose net flow is the extension rate ``l'``
    (m/s): connect a force source, a cylinder's rod port or a screw jack to it (a bond
    *into* the junction delivers ``F l'``). Each moving end reaches its body through
    MTFs modulated by the line's direction ``u``: ``-s u_x`` to ``G_x``, ``-s u_y`` to
    ``G_y`` and ``-s (r x u)`` to ``w`` (``s`` = +1 at the end, -1 at the start, ``r``
    from the body's centre), so the body receives ``s F u`` at the point; the slider's
    ``x`` and ``y`` ports likewise (the guide takes the vertical part).

    Adds the signals ``<name>_length`` (m), ``<name>_direction_x``/``_z`` and
    ``<name>_velocity`` (m/s, extension rate).

    Parameters
    ----------
    lift
        The lift's bond graph (changed in place).
    placement
        The actuator line.
    stages
        n.
    name
        Prefix of the added elements and signals.

    Returns
    -------
    str
        The line junction's name.
    """
    start, end = (_point_expressions(p, stages) for p in (placement.start, placement.end))
    line = f"{name}_line"
    lift.add(line, "0", description="actuator line: effort F, net flow the extension rate")
    dx, dz = f"({end[0]} - {start[0]})", f"({end[1]} - {start[1]})"
    lift.signal(f"{name}_length", f"sqrt({dx}^2 + {dz}^2)")
    lift.signal(f"{name}_direction_x", f"{dx}/{name}_length")
    lift.signal(f"{name}_direction_z", f"{dz}/{name}_length")
    ux, uz = f"{name}_direction_x", f"{name}_direction_z"
    rates = []
    for sign, (_, _, body, rx, rz) in ((-1.0, start), (1.0, end)):
        if body is None:
            continue
        side = "start" if sign < 0 else "end"
        if body == "slider":
            ports = {"x": ux, "y": uz}
            targets = {"x": "slider.x", "y": "slider.y"}
        else:
            ports = {"Gx": ux, "Gy": uz, "w": f"({rx}*{uz} - {rz}*{ux})"}
            targets = {"Gx": f"{body}.G_x", "Gy": f"{body}.G_y", "w": f"{body}.w"}
        for key, modulus in ports.items():
            element = f"{name}_{side}_{key}"
            lift.add(element, "MTF", modulus=f"{-sign!r}*{modulus}")
            lift.connect(targets[key], element)  # port 1: the body's velocity
            lift.connect(element, line)  # port 2: minus its part of the extension rate
            rates.append(f"{element}.f2")
    # each MTF passes on minus its end's share of the extension rate
    lift.signal(f"{name}_velocity", f"-({' + '.join(rates)})" if rates else "0")
    return line


def _position_text(attachment: Attachment, stages: int, theta: str
                   ) -> tuple[str, str, str, str]:
    """``(x, z, dx/dtheta, dz/dtheta)`` of :meth:`Attachment.position` as expression texts
    in the lift's parameters (``length``) and the angle expression ``theta``."""
    c, s = f"cos({theta})", f"sin({theta})"
    if attachment.kind == "ground":
        return repr(attachment.x), repr(attachment.z), "0", "0"
    if attachment.kind == "slider":
        return f"(length*{c} + {attachment.x!r})", repr(attachment.z), f"(-length*{s})", "0"
    if attachment.kind == "platform":
        return (repr(attachment.x), f"({stages}*length*{s} + {attachment.z!r})", "0",
                f"({stages}*length*{c})")
    a, d, link = attachment.at, attachment.offset, attachment.link
    assert link is not None  # a link attachment names its link
    level = int(link[1:]) - 1 + a
    if link[0] == "A":
        return (f"({a!r}*length*{c} - {d!r}*{s})", f"({level!r}*length*{s} + {d!r}*{c})",
                f"(-{a!r}*length*{s} - {d!r}*{c})", f"({level!r}*length*{c} - {d!r}*{s})")
    return (f"({1 - a!r}*length*{c} - {d!r}*{s})", f"({level!r}*length*{s} - {d!r}*{c})",
            f"(-{1 - a!r}*length*{s} - {d!r}*{c})", f"({level!r}*length*{c} + {d!r}*{s})")


def holding_force_text(placement: Placement, stages: int, theta: str) -> str:
    """The static actuator force (N, apart) as an expression of the lift's parameters.

    :func:`static_actuator_force` written out, ``V'(theta) / l'(theta)``.

    Parameters
    ----------
    placement
        The actuator line.
    stages
        n.
    theta
        The lift angle (rad) as expression text (e.g. the angle at the start).
    """
    x0, z0, dx0, dz0 = _position_text(placement.start, stages, theta)
    x1, z1, dx1, dz1 = _position_text(placement.end, stages, theta)
    ex, ez = f"({x1} - {x0})", f"({z1} - {z0})"
    rate = f"(({ex}*({dx1} - {dx0}) + {ez}*({dz1} - {dz0}))/sqrt({ex}^2 + {ez}^2))"
    n = int(stages)
    potential = f"(gravity*length*cos({theta})*(platform_mass*{n} + link_mass*{n * n}))"
    return f"({potential}/{rate})"


def length_text(placement: Placement, stages: int, theta: str) -> str:
    """The actuator length (m) as an expression of the lift's parameters.

    :func:`actuator_length` written out.

    Parameters
    ----------
    placement
        The actuator line.
    stages
        n.
    theta
        The lift angle (rad) as expression text.
    """
    x0, z0, _, _ = _position_text(placement.start, stages, theta)
    x1, z1, _, _ = _position_text(placement.end, stages, theta)
    return f"sqrt(({x1} - {x0})^2 + ({z1} - {z0})^2)"
