"""Names of the integration methods, in a module of its own that imports nothing.

The command line lists them in its help without loading the solvers
(:mod:`bondlift.numerics.simulate` describes each).
"""

from __future__ import annotations

CASADI_METHODS = ("cvodes", "adams")
"""SUNDIALS CVODES methods, run through CasADi."""

SCIPY_METHODS = ("RK45", "DOP853", "Radau", "BDF", "LSODA")
"""Methods of :func:`scipy.integrate.solve_ivp`."""

METHODS = CASADI_METHODS + SCIPY_METHODS
"""Every method :func:`bondlift.numerics.simulate.simulate` accepts."""
