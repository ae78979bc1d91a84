"""The n-stage scissor lift as a bond graph, generated from library components.

Layout (paper-notes s. 2 and Fig. 9): stage i has links ``A<i>`` (rising towards +x)
and ``B<i>`` (rising towards -x), crossed at their centres by pin ``cross<i>``. The
base has the fixed pin (ground to the bottom of A1) and the slider (pinned to the
bottom of B1). Stages join at ``knee_right<i>`` (top of A_i to bottom of B_{i+1},
at x = s) and ``knee_left<i>`` (top of B_i to bottom of A_{i+1}, at x = 0). The
platform rides on ``top_pin`` (top of B_n) and ``roller`` (top of A_n, vertical
contact only). Every joint has parasitic stiffness and damping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError
from bondlift.library.mechanisms import pin
from bondlift.library.planar import (
    STANDARD_GRAVITY,
    applied_effort,
    ground,
    point_mass,
    revolute_joint,
    rigid_link,
    slider,
)
from bondlift.scissor.geometry import angle_at_height


@dataclass(frozen=True)
class LiftDesign:
    """The numbers of a scissor lift (SI).

    Attributes
    ----------
    stages
        Number of stages n (>= 1).
    length, link_mass
        Link length L (m) pin to pin, link mass m (kg).
    platform_mass
        Platform plus payload M_p (kg).
    slider_mass, slider_friction
        Slider mass m_s (kg) and viscous friction (N s/m).
    joint_stiffness, joint_damping
        Parasitic pin stiffness k (N/m) and damping c (N s/m) per axis.
    gravity
        g (m/s^2).
    link_inertia
        Centroidal inertia J_G (kg m^2); default m L^2 / 12.
    """

    stages: int
    length: float
    link_mass: float
    platform_mass: float
    slider_mass: float
    slider_friction: float = 0.0
    joint_stiffness: float = 1e8
    joint_damping: float = 5e4
    gravity: float = STANDARD_GRAVITY
    link_inertia: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.stages, int | np.integer) or self.stages < 1:
            raise ModelError(f"must be a whole number >= 1, got {self.stages!r}", "stages")
        for key in ("length", "link_mass", "platform_mass", "slider_mass", "joint_stiffness"):
            if not getattr(self, key) > 0:
                raise ModelError(f"must be positive, got {getattr(self, key)!r}", key)

    @property
    def platform_weight(self) -> float:
        return self.platform_mass * self.gravity

    @property
    def links_weight(self) -> float:
        return 2 * self.stages * self.link_mass * self.gravity


def build_lift(design: LiftDesign, initial_height: float,
               slider_force: str | float = 0.0, formulation: str = "parasitic") -> BondGraph:
    """The lift's bond graph at ``initial_height`` (m) with a prescribed slider force.

    Parameters
    ----------
    design
        The lift.
    initial_height
        Platform height H (m) at t = 0, in 0 < H < n L.
    slider_force
        Horizontal force on the slider (N, +x away from the fixed pin): an expression
        of ``t`` and the model's names.

    Returns
    -------
    BondGraph
        See :func:`build_mechanism`.
    """
    lift = build_mechanism(design, initial_height, formulation)
    lift.instantiate("drive", applied_effort(), inputs={"value": slider_force})
    lift.connect("drive.port", "slider.x")
    return lift


JOINT_AXES = {"roller": "y"}


FORMULATIONS = ("parasitic", "exact")


def joint_names(stages: int, formulation: str = "parasitic") -> list[str]:
    """Names of the lift's joints, base to platform.

    The exact formulation has no roller: with ideal pins the level platform is fully
    located by the top pin, and a roller would be a redundant constraint.
    """
    names = ["fixed", "slide"]
    for i in range(1, stages + 1):
        names.append(f"cross{i}")
        if i < stages:
            names += [f"knee_right{i}", f"knee_left{i}"]
    return [*names, "top_pin"] + (["roller"] if formulation == "parasitic" else [])


def lift_angle_expression(stages: int) -> str:
    """theta at t = 0 (rad) as an expression of the parameters ``initial_height`` and
    ``length``: ``asin(H0 / (n L))``."""
    return f"asin(initial_height/({int(stages)}*length))"


def holding_force_expression(stages: int) -> str:
    """The static slider force (N, +x) at the initial height, in the lift's parameters.

    ``F = -n (M_p + n m) g cot(theta0)``, the closed form of
    :func:`~bondlift.scissor.geometry.static_slider_force` (W_a / 2 = n m g).
    """
    n = int(stages)
    return (f"-{n}*(platform_mass + {n}*link_mass)*gravity/"
            f"tan({lift_angle_expression(n)})")


def mechanism_parameters(design: LiftDesign, initial_height: float,
                         formulation: str = "parasitic") -> dict[str, float]:
    """The top-level parameters of :func:`build_mechanism` for ``design`` (SI).

    Every number of the mechanism is one of these; the components bind theirs to
    expressions of them, so one compiled lift serves any design of the same structure
    (stages and formulation) by changing the parameter vector only.

    Returns
    -------
    dict
        ``length`` (m), ``link_mass`` (kg), ``link_inertia`` (kg m^2), ``platform_mass``
        (kg), ``slider_mass`` (kg), ``slider_friction`` (N s/m), ``gravity`` (m/s^2),
        ``initial_height`` (m) and, for the parasitic formulation, ``joint_stiffness``
        (N/m) and ``joint_damping`` (N s/m).
    """
    L = float(design.length)
    inertia = design.link_inertia if design.link_inertia is not None \
        else design.link_mass * L * L / 12.0
    parameters = {"length": L, "link_mass": float(design.link_mass),
                  "link_inertia": float(inertia), "platform_mass": float(design.platform_mass),
                  "slider_mass": float(design.slider_mass),
                  "slider_friction": float(design.slider_friction),
                  "gravity": float(design.gravity), "initial_height": float(initial_height)}
    if formulation == "parasitic":
        parameters["joint_stiffness"] = float(design.joint_stiffness)
        parameters["joint_damping"] = float(design.joint_damping)
    return parameters


def build_mechanism(design: LiftDesign, initial_height: float,
                    formulation: str = "parasitic") -> BondGraph:
    """The lift mechanism (links, slider, platform, joints) at ``initial_height`` (m).

    ``formulation`` is ``"parasitic"`` (the paper's: every pin a stiff spring-damper)
    or ``"exact"`` (ideal pins held by Lagrange multipliers the compiler solves for).

    The graph declares the top-level parameters of :func:`mechanism_parameters`; every
    component parameter (port coordinates, masses, inertias, initial poses) is bound to
    an expression of them, so that changing the parameter vector of the compiled model
    changes the design.

    The slider's velocity port ``slider.x`` is left free for a drive.

    Returns
    -------
    BondGraph
        With signals ``platform_height`` (m), ``platform_velocity`` (m/s),
        ``platform_acceleration`` (m/s^2), ``link_angle`` (rad), ``slider_position``
        (m), ``slider_velocity`` (m/s), ``slider_acceleration`` (m/s^2), and
        ``pin_force_<joint>_x``/``_y`` (N, the force on the joint's second body).
    """
    n, L = design.stages, design.length
    theta = angle_at_height(initial_height, n, L)
    s, h = L * np.cos(theta), L * np.sin(theta)
    if formulation not in FORMULATIONS:
        raise ModelError(f"formulation must be one of {', '.join(FORMULATIONS)}, got "
                         f"{formulation!r}", "formulation")
    exact = formulation == "exact"
    lift = BondGraph(f"scissor{n}")
    for name, value in mechanism_parameters(design, initial_height, formulation).items():
        lift.parameter(name, value)
    angle = lift_angle_expression(n)
    lift.instantiate("base", ground())
    if exact:
        # ideal pins keep every link at the one lift angle: the poses follow from it, so
        # the loops cannot drift apart (velocities are held by the constraints)
        lift.integrator("lift_angle", "A1.w.f", angle)
    for i in range(1, n + 1):
        # the factories check the numbers; the bindings make them parameters
        centre = {"x0": s / 2, "y0": (i - 0.5) * h}
        ports = {"A": (-L / 2, 0.0), "B": (L / 2, 0.0), "C": (0.0, 0.0)}
        bound = {"mass": "link_mass", "inertia": "link_inertia", "gravity": "gravity",
                 "A_a": "-length/2", "B_a": "length/2",
                 "x0": f"length*cos({angle})/2", "y0": f"{i - 0.5}*length*sin({angle})"}
        pose = {"x_in": "length*cos(lift_angle)/2",
                "y_in": f"{i - 0.5}*length*sin(lift_angle)"}
        for name, theta0, theta0_bound, angle_in in (
                (f"A{i}", theta, angle, "lift_angle"),
                (f"B{i}", np.pi - theta, f"pi - {angle}", "pi - lift_angle")):
            lift.instantiate(name, rigid_link(design.link_mass, L, design.link_inertia, ports,
                                              design.gravity, theta0, name=name,
                                              driven_pose=exact, **centre),
                             parameters={**bound, "theta0": theta0_bound},
                             inputs={**pose, "theta_in": angle_in} if exact else None)
    lift.instantiate("slider", slider(design.slider_mass, design.slider_friction, s,
                                      driven_pose=exact),
                     parameters={"mass": "slider_mass", "friction": "slider_friction",
                                 "position0": f"length*cos({angle})"},
                     inputs={"position_in": "length*cos(lift_angle)"} if exact else None)
    lift.instantiate("platform", point_mass(design.platform_mass, design.gravity, 0.0, n * h,
                                            driven_pose=exact),
                     parameters={"mass": "platform_mass", "gravity": "gravity",
                                 "y0": "initial_height"},
                     inputs={"x_position_in": 0.0,
                             "y_position_in": f"{n}*length*sin(lift_angle)"} if exact else None)
    joints = [("fixed", "base", "A1.A"), ("slide", "B1.A", "slider")]
    for i in range(1, n + 1):
        joints.append((f"cross{i}", f"A{i}.C", f"B{i}.C"))
        if i < n:
            joints.append((f"knee_right{i}", f"A{i}.B", f"B{i + 1}.A"))
            joints.append((f"knee_left{i}", f"B{i}.B", f"A{i + 1}.A"))
    joints.append(("top_pin", f"B{n}.B", "platform"))
    compliance = None if exact else {"stiffness": "joint_stiffness", "damping": "joint_damping"}
    for name, first, second in joints:
        lift.instantiate(name, revolute_joint(None if exact else design.joint_stiffness,
                                              design.joint_damping), parameters=compliance)
        _pin_to(lift, name, first, second)
    if not exact:
        lift.instantiate("roller", revolute_joint(design.joint_stiffness, design.joint_damping,
                                                  axes="y"), parameters=compliance)
        lift.connect(f"A{n}.B_y", "roller.first_y")
        lift.connect("roller.second_y", "platform.y")
    lift.signal("platform_height", "platform.y_position")
    lift.signal("platform_velocity", "platform.y.f")
    lift.signal("platform_acceleration", "platform.inertia_y.e/platform_mass")
    lift.signal("link_angle", "A1.theta")
    lift.signal("slider_position", "slider.position")
    lift.signal("slider_velocity", "slider.x.f")
    lift.signal("slider_acceleration", "slider.inertia.e/slider_mass")
    for joint in joint_names(n, formulation):
        for axis in JOINT_AXES.get(joint, "xy"):
            lift.signal(f"pin_force_{joint}_{axis}", f"{joint}.force_{axis}")
    return lift


def _pin_to(lift: BondGraph, joint: str, first: str, second: str) -> None:
    if second in ("slider", "platform"):
        for axis in ("x", "y"):
            lift.connect(f"{first}_{axis}", f"{joint}.first_{axis}")
            lift.connect(f"{joint}.second_{axis}", f"{second}.{axis}")
        return
    pin(lift, joint, first, second)
