"""The n-stage scissor lift as a bond graph, generated from library components.

Layout (paper-notes s. 2 and Fig. 9): stage i has links ``A<i>`` (rising towards +x)
and ``B<i>`` (rising towards -x), crossed at their centres by pin ``cross<i>``. The
base has the fixed pin (ground to the bottom of A1) and the slider (pinned to the
bottom of B1). Stages join at ``knee_right<i>`` (top of A_i to bottom of B_{i+1},
at x = s) and ``knee_left<i>`` (top of B_i to bottom of A_{i+1}, at x = 0).

The platform is a rigid body that can rotate, in both formulations. It rides on
``top_pin`` (top of B_n, platform x = 0, above the fixed pin) and on ``roller`` (top of
A_n, at x = s = L cos(theta); vertical contact only, the roller slides along the
platform). Its centre of mass (platform plus payload) sits at ``load_position`` a from
the top pin towards the roller, so the two supports share its weight W statically
determinately: W a / s on the roller, W (1 - a/s) on the top pin. The two supports hold
its rotation, so it stays level. With ``formulation="parasitic"`` every joint has
parasitic stiffness and damping; with ``"exact"`` every joint is ideal.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import KW_ONLY, dataclass

import numpy as np

from bondlift.core.expressions import parse_expression, symbol
from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError
from bondlift.library.planar import (
    applied_effort,
    ground,
    pin,
    revolute_joint,
    rigid_link,
    roller_contact,
    slider,
)
from bondlift.scissor.geometry import angle_at_height
from bondlift.scissor.joints import FORMULATIONS, JOINT_AXES, joint_connections, joint_names
from bondlift.units import STANDARD_GRAVITY


@dataclass(frozen=True)
class LiftDesign:
    """The numbers of a bare scissor mechanism (SI), for building it without a lift file.

    A lift file's lift (:class:`~bondlift.scissor.spec.LiftSpec`) is built from its own
    parameters (:func:`~bondlift.scissor.spec.design_parameters`); this record gives the
    same parameters for a mechanism alone (:func:`mechanism_parameters`). Everything after
    ``slider_mass`` is keyword-only.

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
    platform_load_position
        Horizontal distance a (m) of the centre of mass of platform plus payload from the
        top pin towards the roller, fixed to the platform, in 0 <= a <= L; default L / 2.
    platform_inertia
        Moment of inertia of platform plus payload about that centre of mass (kg m^2);
        default M_p L^2 / 12 (a uniform deck one link long). The platform stays level, so
        it does not change the motion; with parasitic pins it sets the frequency of the
        platform's (tiny) tilt mode.
    """

    stages: int
    length: float
    link_mass: float
    platform_mass: float
    slider_mass: float
    _: KW_ONLY
    slider_friction: float = 0.0
    joint_stiffness: float = 1e8
    joint_damping: float = 5e4
    gravity: float = STANDARD_GRAVITY
    link_inertia: float | None = None
    platform_load_position: float | None = None
    platform_inertia: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.stages, int | np.integer) or self.stages < 1:
            raise ModelError(f"must be a whole number >= 1, got {self.stages!r}", "stages")
        for key in ("length", "link_mass", "platform_mass", "slider_mass", "joint_stiffness"):
            if not getattr(self, key) > 0:
                raise ModelError(f"must be positive, got {getattr(self, key)!r}", key)
        a = self.load_position
        if not 0.0 <= a <= self.length:
            raise ModelError(f"must lie in 0 m <= a <= L = {self.length:g} m (from the top "
                             f"pin towards the roller), got {a:g} m", "platform_load_position")
        if self.platform_inertia is not None and not self.platform_inertia > 0:
            raise ModelError(f"must be positive, got {self.platform_inertia!r}",
                             "platform_inertia")

    @property
    def load_position(self) -> float:
        """a (m): the platform's centre of mass from the top pin towards the roller."""
        if self.platform_load_position is None:
            return self.length / 2.0
        return float(self.platform_load_position)

    @property
    def platform_rotational_inertia(self) -> float:
        """J_p (kg m^2) about the platform's centre of mass."""
        if self.platform_inertia is None:
            return self.platform_mass * self.length**2 / 12.0
        return float(self.platform_inertia)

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
    formulation
        ``"parasitic"`` or ``"exact"`` pins.

    Returns
    -------
    BondGraph
        See :func:`build_mechanism`.
    """
    lift = build_mechanism(design, initial_height, formulation)
    lift.instantiate("drive", applied_effort(), inputs={"value": slider_force})
    lift.connect("drive.port", "slider.x")
    return lift


def lift_angle_expression(stages: int) -> str:
    """theta at t = 0 (rad) as an expression of the parameters: ``asin(H0 / (n L))``.

    Parameters
    ----------
    stages
        Number of stages n.

    Returns
    -------
    str
        In ``initial_height`` (m) and ``length`` (m).
    """
    return f"asin(initial_height/({int(stages)}*length))"


def holding_force_expression(stages: int) -> str:
    """The static slider force (N, +x) at the initial height, in the lift's parameters.

    ``F = -n (M_p + n m) g cot(theta0)``, the closed form of
    :func:`~bondlift.scissor.geometry.static_slider_force` (W_a / 2 = n m g).

    Parameters
    ----------
    stages
        Number of stages n.

    Returns
    -------
    str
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

    Parameters
    ----------
    design
        The mechanism.
    initial_height
        Platform height H (m) at t = 0.
    formulation
        ``"parasitic"`` (with the joints' stiffness and damping) or ``"exact"``.

    Returns
    -------
    dict
        ``length`` (m), ``link_mass`` (kg), ``link_inertia`` (kg m^2), ``platform_mass``
        (kg), ``platform_load_position`` (m, a from the top pin), ``platform_inertia``
        (kg m^2), ``slider_mass`` (kg), ``slider_friction`` (N s/m), ``gravity``
        (m/s^2), ``initial_height`` (m) and, for the parasitic formulation,
        ``joint_stiffness`` (N/m) and ``joint_damping`` (N s/m).
    """
    L = float(design.length)
    inertia = design.link_inertia if design.link_inertia is not None \
        else design.link_mass * L * L / 12.0
    parameters = {"length": L, "link_mass": float(design.link_mass),
                  "link_inertia": float(inertia), "platform_mass": float(design.platform_mass),
                  "platform_load_position": design.load_position,
                  "platform_inertia": design.platform_rotational_inertia,
                  "slider_mass": float(design.slider_mass),
                  "slider_friction": float(design.slider_friction),
                  "gravity": float(design.gravity), "initial_height": float(initial_height)}
    if formulation == "parasitic":
        parameters["joint_stiffness"] = float(design.joint_stiffness)
        parameters["joint_damping"] = float(design.joint_damping)
    return parameters


def build_mechanism(design: LiftDesign, initial_height: float,
                    formulation: str = "parasitic") -> BondGraph:
    """The lift mechanism (links, slider, platform, joints) of ``design``.

    Parameters
    ----------
    design
        The mechanism's numbers.
    initial_height
        Platform height H (m) at t = 0, in 0 < H < n L.
    formulation
        ``"parasitic"`` (the paper's: every pin a stiff spring-damper) or ``"exact"``
        (ideal pins held by Lagrange multipliers the compiler solves for).

    Returns
    -------
    BondGraph
        :func:`mechanism_graph` with the parameters :func:`mechanism_parameters`.
    """
    return mechanism_graph(design.stages,
                           mechanism_parameters(design, initial_height, formulation),
                           formulation)


def bound_values(graph: BondGraph, bindings: Mapping[str, str | float]) -> dict[str, float]:
    """The numbers (SI) of parameter bindings, evaluated at ``graph``'s parameter values.

    A component factory checks and records numbers; its instance binds the same
    parameters to expressions of the graph's. Taking the numbers from the bindings keeps
    one source for both.

    Parameters
    ----------
    graph
        The graph whose top-level parameters (SI values) the bindings use.
    bindings
        Component parameter name to an expression of the graph's parameters.

    Returns
    -------
    dict
        Component parameter name to its value (SI).
    """
    values = {symbol(name): value for name, value in graph.parameters.items()}
    return {key: float(parse_expression(expression, f"binding {key!r}").xreplace(values))
            for key, expression in bindings.items()}


def mechanism_graph(stages: int, parameters: Mapping[str, float],
                    formulation: str = "parasitic") -> BondGraph:
    """The lift mechanism (links, slider, platform, joints) on its top-level parameters.

    Parameters
    ----------
    stages
        Number of stages n.
    parameters
        The graph's top-level parameters (SI), declared in this order: at least those of
        :func:`mechanism_parameters`; a lift's :func:`~bondlift.scissor.spec.design_parameters`
        also declare its drive's and reference's.
    formulation
        ``"parasitic"`` (the paper's: every pin a stiff spring-damper) or ``"exact"``
        (ideal pins held by Lagrange multipliers the compiler solves for).

    Every component parameter (port coordinates, masses, inertias, initial poses) is bound
    to an expression of the top-level parameters, so changing the parameter vector of the
    compiled model changes the design; the factories get the values of those bindings.

    The slider's velocity port ``slider.x`` is left free for a drive.

    Returns
    -------
    BondGraph
        With signals ``platform_height`` (m, of the platform's pin line at its centre of
        mass), ``platform_velocity`` (m/s), ``platform_acceleration`` (m/s^2),
        ``platform_tilt`` (rad, counter-clockwise; 0 with ideal pins), ``link_angle``
        (rad), ``slider_position`` (m), ``slider_velocity`` (m/s),
        ``slider_acceleration`` (m/s^2), and ``pin_force_<joint>_x``/``_y`` (N).

    Notes
    -----
    A pin-force signal is the force **on the joint's second body, by its first body**,
    in the global frame (x along the base away from the fixed pin, y up); the first body
    feels the opposite. The joints, as (first body, second body): ``fixed`` (ground,
    A1 bottom), ``slide`` (B1 bottom, slider), ``cross<i>`` (A_i centre, B_i centre),
    ``knee_right<i>`` (A_i top, B_{i+1} bottom), ``knee_left<i>`` (B_i top, A_{i+1}
    bottom), ``top_pin`` (B_n top, platform), ``roller`` (A_n top, platform; y only).
    See ``docs/sign-conventions.md``.
    """
    n = int(stages)
    angle_at_height(parameters["initial_height"], n, parameters["length"])  # reachable?
    if formulation not in FORMULATIONS:
        raise ModelError(f"formulation must be one of {', '.join(FORMULATIONS)}, got "
                         f"{formulation!r}", "formulation")
    exact = formulation == "exact"
    lift = BondGraph(f"scissor{n}")
    for name, number in parameters.items():
        lift.parameter(name, number)
    angle = lift_angle_expression(n)
    lift.instantiate("base", ground())
    if exact:
        # ideal pins keep every link at the one lift angle: the poses follow from it, so
        # the loops cannot drift apart (velocities are held by the constraints)
        lift.integrator("lift_angle", "A1.omega", angle)
    for i in range(1, n + 1):
        pose: dict[str, str | float] = {"x_in": "length*cos(lift_angle)/2",
                                         "y_in": f"{i - 0.5}*length*sin(lift_angle)"}
        for name, theta0, angle_in in ((f"A{i}", angle, "lift_angle"),
                                       (f"B{i}", f"pi - {angle}", "pi - lift_angle")):
            bound: dict[str, str | float] = {
                "mass": "link_mass", "inertia": "link_inertia", "gravity": "gravity",
                "A_a": "-length/2", "B_a": "length/2", "theta0": theta0,
                "x0": f"length*cos({angle})/2", "y0": f"{i - 0.5}*length*sin({angle})"}
            value = bound_values(lift, bound)
            ports = {"A": (value["A_a"], 0.0), "B": (value["B_a"], 0.0), "C": (0.0, 0.0)}
            link = rigid_link(value["mass"], inertia=value["inertia"], ports=ports,
                              gravity=value["gravity"], theta0=value["theta0"],
                              x0=value["x0"], y0=value["y0"], name=name, driven_pose=exact)
            lift.instantiate(name, link, parameters=bound,
                             inputs={**pose, "theta_in": angle_in} if exact else None)
    bound = {"mass": "slider_mass", "friction": "slider_friction",
             "position0": f"length*cos({angle})"}
    value = bound_values(lift, bound)
    lift.instantiate("slider", slider(value["mass"], value["friction"], value["position0"],
                                      driven_pose=exact),
                     parameters=bound,
                     inputs={"position_in": "length*cos(lift_angle)"} if exact else None)
    _add_platform(lift, n, exact)
    compliance: dict[str, str | float] | None = None if exact else {
        "stiffness": "joint_stiffness", "damping": "joint_damping"}
    value = bound_values(lift, compliance or {})
    for name, first, second in joint_connections(n):
        axes = JOINT_AXES.get(name, "xy")
        lift.instantiate(name, revolute_joint(value.get("stiffness"), value.get("damping", 0.0),
                                              axes=axes),
                         parameters=compliance)
        if axes == "xy":
            pin(lift, name, first, second)
        else:
            roller_contact(lift, name, first, second, axis=axes)
    lift.signal("platform_height", "platform.y")
    lift.signal("platform_velocity", "platform.y_velocity")
    lift.signal("platform_acceleration", "platform.y_acceleration")
    lift.signal("platform_tilt", "platform.theta")
    lift.signal("link_angle", "A1.theta")
    lift.signal("slider_position", "slider.position")
    lift.signal("slider_velocity", "slider.velocity")
    lift.signal("slider_acceleration", "slider.acceleration")
    for joint in joint_names(n, formulation):
        for axis in JOINT_AXES.get(joint, "xy"):
            lift.signal(f"pin_force_{joint}_{axis}", f"{joint}.force_{axis}")
    return lift


def _add_platform(lift: BondGraph, stages: int, exact: bool) -> None:
    """The platform: a rigid body on the top pin (port ``pin``) and the roller (port
    ``roller``, sliding along it).

    Its frame is centred on the centre of mass, a = ``platform_load_position`` from the
    top pin; the roller's contact coordinate along the platform is where the top of A_n
    is now, projected on the platform's axis, so its lever arm follows the lift (an MTF
    modulated by the motion). With ideal pins its pose follows the lift angle (level, at
    x = a, y = n L sin(theta)) like the links'.
    """
    n = stages
    top = f"A{n}"
    along = (f"({top}.x + length*cos({top}.theta)/2 - platform.x)*cos(platform.theta)"
             f" + ({top}.y + length*sin({top}.theta)/2 - platform.y)*sin(platform.theta)")
    inputs: dict[str, str | float] = {"roller_a_in": along}
    if exact:
        inputs.update(theta_in=0.0, x_in="platform_load_position",
                      y_in=f"{n}*length*sin(lift_angle)")
    bound: dict[str, str | float] = {
        "mass": "platform_mass", "inertia": "platform_inertia", "gravity": "gravity",
        "pin_a": "-platform_load_position", "x0": "platform_load_position",
        "y0": "initial_height"}
    value = bound_values(lift, {**bound, "roller_a": f"length*cos({lift_angle_expression(n)})"
                                                     " - platform_load_position"})
    body = rigid_link(value["mass"], inertia=value["inertia"],
                      ports={"pin": (value["pin_a"], 0.0), "roller": (value["roller_a"], 0.0)},
                      gravity=value["gravity"], theta0=0.0, x0=value["x0"], y0=value["y0"],
                      driven_pose=exact, sliding_ports=("roller",), name="Platform")
    lift.instantiate("platform", body, parameters=bound, inputs=inputs)

