r"""Peer: the 2-stage lift as a MuJoCo multibody model (MJCF built in Python).

Model
-----
The lift moves in MuJoCo's x-z plane (z up); every hinge turns about +y.
A kinematic tree is cut out of the closed chain and the loops are closed with
``<equality><connect/>`` constraints:

* ``A1`` is hinged to the world at the fixed pin (origin);
* ``slider`` runs on a slide joint along x, ``B1`` is hinged on it;
* stage ``i + 1``: ``B_{i+1}`` is hinged at the top of ``A_i`` (right knee),
  ``A_{i+1}`` at the top of ``B_i`` (left knee);
* ``platform`` runs on a slide joint along z from the world;
* connects: the cross pin of every stage (centre of ``A_i`` to centre of
  ``B_i``) and the top pin (top of ``B_n`` to the platform).  The roller (top
  of ``A_n`` under the platform) is implied by the rigid geometry and would
  only add a redundant constraint, so it is left out.

Links are uniform: mass ``LINK_MASS`` (kg) at the link centre and inertia
``m L**2 / 12`` (kg m^2) about y (the x and z moments do not enter, the
motion is planar).  No geoms, hence no contacts.  The constant slider force
is a ``<motor>`` actuator on the slide joint with ``ctrl = SLIDER_FORCE`` (N).
The model is built in the initial configuration (``H0``), so ``qpos0`` is
exact and every constraint is initially satisfied; the lift starts at rest.

MuJoCo's equality constraints are soft (a spring-damper in constraint space
set by ``solref`` and a mixing impedance set by ``solimp``).  Two settings:

* ``"default"``: MuJoCo's defaults ``solref = (0.02, 1)``,
  ``solimp = (0.9, 0.95, 0.001)``; the constraint softness alone costs about
  4e-4 m of height.
* ``"stiff"``: ``solref = (2 timestep, 1)`` (the stiffest MuJoCo allows with
  its reference safety on) and ``solimp = (0.9999, 0.9999, 0.001)``.

``H(t)`` is the platform body's z position: its body offset plus the slide
joint's ``qpos`` (read after each ``mj_step`` call, i.e. at the new time;
``data.xpos`` would still hold the previous step's kinematics).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import mujoco
import numpy as np
from numpy.typing import NDArray

from benchmarks.peers import lift_reference as lift

__all__ = [
    "CONSTRAINTS",
    "DEFAULT_INTEGRATOR",
    "DEFAULT_TIMESTEP",
    "build_mujoco",
    "mjcf",
    "mujoco_lift",
]

FloatArray = NDArray[np.float64]
Result = tuple[FloatArray, FloatArray]

DEFAULT_TIMESTEP: float = 1.0e-3
"""Default time step (s); MuJoCo's own default is 2e-3 s."""
DEFAULT_INTEGRATOR: str = "implicitfast"
"""Default integrator (MuJoCo's recommended one; its own default is ``Euler``)."""
CONSTRAINTS: tuple[str, ...] = ("default", "stiff")
"""Names of the constraint softness settings (see the module docstring)."""


def _solver_parameters(constraints: str, timestep: float) -> tuple[str, str]:
    """``solref`` and ``solimp`` attribute strings of a softness setting."""
    if constraints == "default":
        return "0.02 1", "0.9 0.95 0.001"
    if constraints == "stiff":
        return f"{2.0 * timestep!r} 1", "0.9999 0.9999 0.001"
    raise ValueError(f"constraints must be one of {CONSTRAINTS}, got {constraints!r}")


def mjcf(
    timestep: float = DEFAULT_TIMESTEP,
    integrator: str = DEFAULT_INTEGRATOR,
    constraints: str = "default",
    stages: int = lift.STAGES,
) -> str:
    """Return the MJCF model of the lift in its initial configuration.

    Parameters
    ----------
    timestep : float, optional
        Time step (s).
    integrator : str, optional
        MuJoCo integrator: ``"Euler"``, ``"implicitfast"``, ``"implicit"``
        or ``"RK4"``.
    constraints : str, optional
        Softness of the loop closures, one of :data:`CONSTRAINTS`.
    stages : int, optional
        Number of stages n (-).

    Returns
    -------
    str
        The MJCF (XML) text.
    """
    solref, solimp = _solver_parameters(constraints, timestep)
    length, mass = lift.L, lift.LINK_MASS
    inertia = mass * length**2 / 12.0
    theta = math.asin(lift.H0 / (stages * length))
    s, h = length * math.cos(theta), length * math.sin(theta)

    def body(
        name: str, pos: tuple[float, float], centre: tuple[float, float], children: str = ""
    ) -> str:
        """A link hinged at its frame origin ``pos`` (relative to the parent)."""
        return (
            f'<body name="{name}" pos="{pos[0]!r} 0 {pos[1]!r}">'
            f'<joint name="{name}_pin" type="hinge" axis="0 1 0"/>'
            f'<inertial pos="{centre[0]!r} 0 {centre[1]!r}" mass="{mass!r}" '
            f'diaginertia="{inertia!r} {inertia!r} {inertia!r}"/>{children}</body>'
        )

    # The link frames are not rotated: A links run (s, h), B links (-s, h) from
    # their lower pin. Stage i+1 hangs off stage i crosswise, so build top-down.
    a_chain, b_chain = "", ""  # subtree hanging off the top of A_i / B_i
    for i in range(stages, 0, -1):
        a_knee = body(f"B{i + 1}", (s, h), (-s / 2, h / 2), b_chain) if i < stages else ""
        b_knee = body(f"A{i + 1}", (-s, h), (s / 2, h / 2), a_chain) if i < stages else ""
        a_chain, b_chain = a_knee, b_knee
    # a_chain now hangs off A1's top, b_chain off B1's top
    tree_a = body("A1", (0.0, 0.0), (s / 2, h / 2), a_chain)
    tree_b = body("B1", (0.0, 0.0), (-s / 2, h / 2), b_chain)

    soft = f'solref="{solref}" solimp="{solimp}"'
    equality = [
        f'<connect name="cross{i}" body1="A{i}" body2="B{i}" '
        f'anchor="{s / 2!r} 0 {h / 2!r}" {soft}/>'
        for i in range(1, stages + 1)
    ]
    top_b = f"B{stages}"
    equality.append(
        f'<connect name="top_pin" body1="{top_b}" body2="platform" anchor="{-s!r} 0 {h!r}" {soft}/>'
    )
    return f"""<mujoco model="scissor_lift_{stages}">
  <option timestep="{timestep!r}" integrator="{integrator}" gravity="0 0 {-lift.G!r}"/>
  <worldbody>
    {tree_a}
    <body name="slider" pos="{s!r} 0 0">
      <joint name="slide" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="{lift.SLIDER_MASS!r}" diaginertia="1 1 1"/>
      {tree_b}
    </body>
    <body name="platform" pos="0 0 {stages * h!r}">
      <joint name="lift" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{lift.PLATFORM_MASS!r}" diaginertia="1 1 1"/>
    </body>
  </worldbody>
  <equality>
    {" ".join(equality)}
  </equality>
  <actuator>
    <motor name="drive" joint="slide" gear="1"/>
  </actuator>
</mujoco>
"""


def build_mujoco(
    timestep: float = DEFAULT_TIMESTEP,
    integrator: str = DEFAULT_INTEGRATOR,
    constraints: str = "default",
) -> Callable[[], Result]:
    """Build the MuJoCo peer (MJCF text, compiled ``MjModel``, ``MjData``).

    Parameters
    ----------
    timestep : float, optional
        Time step (s); must divide ``DT_OUT``.
    integrator : str, optional
        MuJoCo integrator name.
    constraints : str, optional
        Softness of the loop closures, one of :data:`CONSTRAINTS`.

    Returns
    -------
    Callable[[], tuple[numpy.ndarray, numpy.ndarray]]
        Zero-argument function running the simulation (from the initial
        state, at rest) and returning ``(t, H)``: output times (s) and
        platform height (m), both of shape ``(N_OUT,)``.
    """
    steps = round(lift.DT_OUT / timestep)
    if steps < 1 or abs(steps * timestep - lift.DT_OUT) > 1e-12:
        raise ValueError(f"timestep {timestep} s does not divide DT_OUT = {lift.DT_OUT} s")
    model = mujoco.MjModel.from_xml_string(mjcf(timestep, integrator, constraints))
    data = mujoco.MjData(model)
    platform = model.body("platform").id
    address = model.jnt_qposadr[model.joint("lift").id]
    offset = float(model.body_pos[platform][2])
    t = lift.output_grid()

    def run() -> Result:
        mujoco.mj_resetData(model, data)
        data.ctrl[0] = lift.SLIDER_FORCE
        heights = np.empty(lift.N_OUT)
        heights[0] = offset + data.qpos[address]
        for k in range(1, lift.N_OUT):
            mujoco.mj_step(model, data, nstep=steps)
            heights[k] = offset + data.qpos[address]
        return t.copy(), heights

    return run


def mujoco_lift(
    timestep: float = DEFAULT_TIMESTEP,
    integrator: str = DEFAULT_INTEGRATOR,
    constraints: str = "default",
) -> Result:
    """Build and run the MuJoCo peer; see :func:`build_mujoco`.

    Parameters
    ----------
    timestep : float, optional
        Time step (s).
    integrator : str, optional
        MuJoCo integrator name.
    constraints : str, optional
        Softness of the loop closures, one of :data:`CONSTRAINTS`.

    Returns
    -------
    t : numpy.ndarray
        Output times (s), shape ``(N_OUT,)``.
    H : numpy.ndarray
        Platform height (m), shape ``(N_OUT,)``.
    """
    return build_mujoco(timestep, integrator, constraints)()
