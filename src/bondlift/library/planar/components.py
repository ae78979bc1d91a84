"""Planar bodies and joints: rigid link, point mass, slider, revolute joint.

Ports follow :mod:`bondlift.library.planar.ports` (velocity ports).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError
from bondlift.library.parameters import quantity
from bondlift.units import STANDARD_GRAVITY, to_si

SLIDER_MOMENTUM = "inertia.p"
"""The state of a :func:`slider` holding its momentum along the guide (N s)."""


def _positive(value: float | str, where: str, dimension: str, allow_zero: bool = False) -> float:
    return quantity(value, where, dimension, positive=not allow_zero, non_negative=allow_zero)


def rigid_link(mass: float | str, length: float | str | None = None,
               inertia: float | str | None = None,
               ports: Mapping[str, tuple[float, float]] | None = None,
               gravity: float | str = STANDARD_GRAVITY, theta0: float | str = 0.0,
               x0: float | str = 0.0, y0: float | str = 0.0,
               positions: bool = True, driven_pose: bool = False,
               sliding_ports: Collection[str] = (),
               name: str = "RigidLink") -> BondGraph:
    """A planar rigid body (Karnopp): centre G, angle theta, ports at body points.

    Parameters
    ----------
    mass
        Mass m (kg), positive.
    length
        Pin-to-pin length L (m); default ports ``A`` at (-L/2, 0) and ``B`` at (+L/2, 0).
    inertia
        Centroidal moment of inertia J_G (kg m^2); default m L^2 / 12 (uniform bar).
    ports
        Port name to body coordinates (a, b) from G (m): a along the link axis, b
        perpendicular (to the left of the axis). Overrides the default A and B.
    gravity
        Gravitational acceleration g (m/s^2), acting in -y; 0 for none.
    theta0
        Initial angle (rad) of the link axis to +x.
    x0, y0
        Initial position of the centre G (m), for the position states.
    positions
        Integrate the centre position ``x``, ``y`` as states too (m).
    driven_pose
        Take ``theta`` (and ``x``, ``y``) from the inputs ``theta_in`` (``x_in``,
        ``y_in``) instead of integrating them: for a mechanism whose position is known
        from its own coordinate (exact closed loops), so no redundant position states
        drift apart.
    sliding_ports
        Ports whose coordinate a along the body axis (m) is the input ``<port>_a_in``
        instead of a parameter (default: the a of ``ports``): a contact point that moves
        along the body, such as a roller under a platform. The port's velocity is that of
        the body point under the contact at that instant; only the velocity normal to the
        body should be constrained there (a contact, not a pin), so the sliding does no
        work.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component. Parameters ``mass``, ``inertia``, ``gravity``, ``theta0``, ``x0``,
        ``y0``, ``<port>_a`` (signals for sliding ports), ``<port>_b``.

    States
    ------
    ``px.p``, ``py.p`` (N s) linear momenta; ``pw.p`` (N m s) angular momentum;
    ``theta`` (rad); ``x``, ``y`` (m) if ``positions``.

    Ports
    -----
    ``<port>_x``, ``<port>_y``: velocity of the body point (m/s), force (N) into the body.
    Also ``G_x``, ``G_y`` (centre) and ``w`` (angular velocity rad/s, torque N m).

    Signals
    -------
    ``omega`` (rad/s) angular velocity, ``alpha`` (rad/s^2) angular acceleration;
    ``x_velocity``, ``y_velocity`` (m/s) and ``x_acceleration``, ``y_acceleration``
    (m/s^2) of the centre; ``theta`` (rad) and, with ``positions``, ``x``, ``y`` (m).

    Notes
    -----
    A point at body coordinates (a, b) is at r = (a cos th - b sin th, a sin th + b cos th)
    from G; its velocity is v_G + omega x r, realised by one MTF per axis with moduli
    -r_y(theta) and r_x(theta) on the angular-velocity junction.
    """
    where = f"{name}"
    m = _positive(mass, f"{where}: mass", "kg")
    L = _positive(length, f"{where}: length", "m") if length is not None else None
    if inertia is None:
        if L is None:
            raise ModelError("give 'inertia' or 'length' (for the uniform-bar m L^2/12)",
                             f"{where}: inertia")
        J = m * L * L / 12.0
    else:
        J = _positive(inertia, f"{where}: inertia", "kg*m^2")
    if ports is None:
        if L is None:
            raise ModelError("give 'length' or explicit 'ports'", f"{where}: ports")
        ports = {"A": (-L / 2, 0.0), "B": (L / 2, 0.0)}
    if not ports:
        raise ModelError("a link needs at least one port", f"{where}: ports")
    unknown = sorted(set(sliding_ports) - set(ports))
    if unknown:
        raise ModelError(f"sliding ports {', '.join(unknown)} are not among the ports "
                         f"({', '.join(ports)})", f"{where}: sliding_ports")
    g = to_si(gravity, f"{where}: gravity", "m/s^2")
    link = BondGraph(name)
    link.parameter("mass", m, minimum=0)
    link.parameter("inertia", J, minimum=0)
    link.parameter("gravity", g)
    link.parameter("theta0", to_si(theta0, f"{where}: theta0", "rad"))
    for junction in ("vx", "vy", "w"):
        link.add(junction, "1")
    link.add("px", "I", inertia="mass", description="translational inertia, x")
    link.add("py", "I", inertia="mass", description="translational inertia, y")
    link.add("pw", "I", inertia="inertia", description="rotational inertia about G")
    link.add("weight", "Se", effort="-mass*gravity")
    link.connect("vx", "px")
    link.connect("vy", "py")
    link.connect("w", "pw")
    link.connect("weight", "vy")
    pose_variable(link, "theta", "w.f", "theta0", driven_pose)
    link.parameter("x0", to_si(x0, f"{where}: x0", "m"))
    link.parameter("y0", to_si(y0, f"{where}: y0", "m"))
    if positions:
        pose_variable(link, "x", "vx.f", "x0", driven_pose)
        pose_variable(link, "y", "vy.f", "y0", driven_pose)
    for port, (a, b) in ports.items():
        _add_port(link, port, a, b, where, sliding=port in sliding_ports)
    link.signal("omega", "w.f")
    link.signal("alpha", "pw.e/inertia")
    for axis in ("x", "y"):
        link.signal(f"{axis}_velocity", f"v{axis}.f")
        link.signal(f"{axis}_acceleration", f"p{axis}.e/mass")
    link.expose("G_x", "vx")
    link.expose("G_y", "vy")
    link.expose("w", "w")
    return link


def pose_variable(component: BondGraph, name: str, rate: str, initial: str,
                  driven: bool) -> None:
    """A position variable: integrated from its rate, or taken from input ``<name>_in``.

    Parameters
    ----------
    component
        The component to add the variable to (in place).
    name
        Name of the position variable, e.g. ``"theta"``.
    rate
        Expression of its rate, e.g. ``"w.f"`` (rad/s or m/s).
    initial
        Parameter name of its initial value (rad or m).
    driven
        Take it from input ``<name>_in`` instead of integrating it.
    """
    if driven:
        component.declare_input(f"{name}_in")
        component.signal(name, f"{name}_in")
    else:
        component.integrator(name, rate, initial)


def _add_port(link: BondGraph, port: str, a: float, b: float, where: str,
              sliding: bool = False) -> None:
    along = to_si(a, f"{where}: port {port} a", "m")
    if sliding:
        # the contact moves along the body: its lever arm is a signal of the motion
        link.declare_input(f"{port}_a_in", along)
        link.signal(f"{port}_a", f"{port}_a_in")
    else:
        link.parameter(f"{port}_a", along)
    link.parameter(f"{port}_b", to_si(b, f"{where}: port {port} b", "m"))
    r_x = f"({port}_a*cos(theta) - {port}_b*sin(theta))"
    r_y = f"({port}_a*sin(theta) + {port}_b*cos(theta))"
    for axis, centre, modulus in (("x", "vx", f"-{r_y}"), ("y", "vy", r_x)):
        total, lever, velocity = f"{port}_sum_{axis}", f"{port}_arm_{axis}", f"{port}_{axis}"
        link.add(total, "0", description=f"v_{port}{axis} = v_G{axis} + rotation part")
        link.add(lever, "MTF", modulus=modulus)
        link.add(velocity, "1", description=f"velocity port {port}_{axis}")
        link.connect(centre, total)
        link.connect("w", lever)
        link.connect(lever, total)
        link.connect(total, velocity)
        link.expose(velocity, velocity)


def revolute_joint(stiffness: float | str | None, damping: float | str = 0.0,
                   axes: str = "xy", name: str = "RevoluteJoint") -> BondGraph:
    """A pin between two velocity ports, closed by parasitic stiffness and damping.

    Parameters
    ----------
    stiffness
        Pin stiffness k per axis (N/m), positive; ``None`` for an **ideal** pin (the two
        points move together exactly; the storage elements this makes dependent are
        eliminated by the compiler).
    damping
        Pin damping c per axis (N s/m), non-negative.
    axes
        ``"xy"`` for a pin; ``"x"`` or ``"y"`` for a one-axis contact (a roller).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``stiffness``, ``damping``.

    States
    ------
    ``gap_x.q``, ``gap_y.q``: pin gap (m), first point minus second point.

    Ports
    -----
    ``first_x``, ``first_y``, ``second_x``, ``second_y``: velocity ports of the two points.

    Notes
    -----
    The pin force F = k gap + c d(gap)/dt (signal ``force_x``/``force_y``, N) pulls the
    first point towards the second (-F on the first body, +F on the second).
    """
    if axes not in ("xy", "x", "y"):
        raise ModelError(f"axes must be 'xy', 'x' or 'y', got {axes!r}", f"{name}: axes")
    if stiffness is None:
        return _ideal_joint(axes, name)
    k = _positive(stiffness, f"{name}: stiffness", "N/m")
    c = _positive(damping, f"{name}: damping", "N*s/m", allow_zero=True)
    joint = BondGraph(name)
    joint.parameter("stiffness", k, minimum=0)
    joint.parameter("damping", c, minimum=0, strict=False)
    for axis in axes:
        first, second, pin, relative = (f"first_{axis}", f"second_{axis}", f"pin_{axis}",
                                        f"relative_{axis}")
        joint.add(first, "1")
        joint.add(second, "1")
        joint.add(pin, "0", description=f"pin force, {axis}")
        joint.add(relative, "1", description="relative velocity, first minus second")
        joint.add(f"gap_{axis}", "C", stiffness="stiffness")
        joint.add(f"damper_{axis}", "R", resistance="damping")
        joint.connect(first, pin)
        joint.connect(pin, second)
        joint.connect(pin, relative)
        joint.connect(relative, f"gap_{axis}")
        joint.connect(relative, f"damper_{axis}")
        joint.signal(f"force_{axis}", f"{pin}.e")
        joint.expose(first, first)
        joint.expose(second, second)
    return joint


def _ideal_joint(axes: str, name: str) -> BondGraph:
    joint = BondGraph(name)
    for axis in axes:
        first, second, pin = f"first_{axis}", f"second_{axis}", f"pin_{axis}"
        joint.add(first, "1")
        joint.add(second, "1")
        joint.add(pin, "0", description=f"ideal pin, {axis}: pin force")
        joint.add(f"hold_{axis}", "Sf", constraint=True, flow=0,
                  description="zero relative velocity, held by a Lagrange multiplier")
        joint.connect(first, pin)
        joint.connect(pin, second)
        joint.connect(pin, f"hold_{axis}")
        joint.signal(f"force_{axis}", f"{pin}.e")
        joint.expose(first, first)
        joint.expose(second, second)
    return joint


def slider(mass: float | str, friction: float | str = 0.0, position0: float | str = 0.0,
           axis: str = "x", driven_pose: bool = False, name: str = "Slider") -> BondGraph:
    """A point mass that moves along one axis of a frictional prismatic guide.

    Parameters
    ----------
    mass
        Mass (kg), positive.
    friction
        Viscous friction coefficient in the guide (N s/m), non-negative.
    position0
        Initial position along the axis (m).
    axis
        ``"x"`` or ``"y"``: the free direction; the other one is held by the guide.
    driven_pose
        Take ``position`` from input ``position_in`` instead of integrating it.
    name
        Component name.

    States
    ------
    ``inertia.p`` (N s) momentum; ``position`` (m).

    Ports
    -----
    ``x``, ``y``: velocity ports (the one across the guide has zero velocity).

    Signals
    -------
    ``position`` (m), ``velocity`` (m/s), ``acceleration`` (m/s^2) along the axis;
    ``guide_force`` (N, the guide's reaction).
    """
    if axis not in ("x", "y"):
        raise ModelError(f"axis must be 'x' or 'y', got {axis!r}", f"{name}: axis")
    m = _positive(mass, f"{name}: mass", "kg")
    b = _positive(friction, f"{name}: friction", "N*s/m", allow_zero=True)
    other = "y" if axis == "x" else "x"
    body = BondGraph(name)
    body.parameter("mass", m, minimum=0)
    body.parameter("friction", b, minimum=0, strict=False)
    body.parameter("position0", to_si(position0, f"{name}: position0", "m"))
    body.add(axis, "1", description="free direction")
    body.add("inertia", "I", inertia="mass")
    body.add("guide_friction", "R", resistance="friction")
    body.connect(axis, "inertia")
    body.connect(axis, "guide_friction")
    body.add(other, "1", description="held by the guide")
    body.add("guide", "Sf", flow=0)
    body.connect("guide", other)
    pose_variable(body, "position", f"{axis}.f", "position0", driven_pose)
    body.signal("velocity", f"{axis}.f")
    body.signal("acceleration", "inertia.e/mass")
    body.signal("guide_force", "guide.e")
    body.expose(axis, axis)
    body.expose(other, other)
    return body


def point_mass(mass: float | str, gravity: float | str = STANDARD_GRAVITY,
               x0: float | str = 0.0, y0: float | str = 0.0, driven_pose: bool = False,
               name: str = "PointMass") -> BondGraph:
    """A body that translates in the plane without rotating (e.g. a level platform).

    Parameters
    ----------
    mass
        Mass (kg), positive.
    gravity
        g (m/s^2), in -y.
    x0, y0
        Initial position (m).
    driven_pose
        Take ``x_position``/``y_position`` from inputs ``x_position_in``/``y_position_in``.
    name
        Component name.

    States
    ------
    ``inertia_x.p``, ``inertia_y.p`` (N s); ``x``, ``y`` (m).

    Ports
    -----
    ``x``, ``y``: velocity ports.

    Signals
    -------
    ``x_position``, ``y_position`` (m), ``x_velocity``, ``y_velocity`` (m/s),
    ``x_acceleration``, ``y_acceleration`` (m/s^2).
    """
    m = _positive(mass, f"{name}: mass", "kg")
    body = BondGraph(name)
    body.parameter("mass", m, minimum=0)
    body.parameter("gravity", to_si(gravity, f"{name}: gravity", "m/s^2"))
    body.parameter("x0", to_si(x0, f"{name}: x0", "m"))
    body.parameter("y0", to_si(y0, f"{name}: y0", "m"))
    for axis in ("x", "y"):
        body.add(axis, "1")
        body.add(f"inertia_{axis}", "I", inertia="mass")
        body.connect(axis, f"inertia_{axis}")
        pose_variable(body, f"{axis}_position", f"{axis}.f", f"{axis}0", driven_pose)
        body.signal(f"{axis}_velocity", f"{axis}.f")
        body.signal(f"{axis}_acceleration", f"inertia_{axis}.e/mass")
        body.expose(axis, axis)
    body.add("weight", "Se", effort="-mass*gravity")
    body.connect("weight", "y")
    return body
