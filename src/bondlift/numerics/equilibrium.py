"""Static equilibrium of a compiled model: states that make chosen rates vanish."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from bondlift.errors import ModelError
from bondlift.numerics.compiled import CompiledModel


def equilibrium(model: CompiledModel, x0: np.ndarray, free: Sequence[str],
                balanced: Sequence[str], parameters: Mapping[str, float] | None = None,
                t: float = 0.0, iterations: int = 20, tolerance: float = 1e-9) -> np.ndarray:
    """Adjust the ``free`` states so that the rates of the ``balanced`` states vanish.

    Gauss-Newton with the exact Jacobian; where the free states outnumber the
    independent conditions (a statically indeterminate structure) the minimum-norm
    correction is taken.

    Parameters
    ----------
    model
        The compiled model.
    x0
        Starting state vector.
    free
        Names of the states to adjust (e.g. the parasitic pin gaps ``*.q``).
    balanced
        Names of the states whose rates must be zero (e.g. the momenta ``*.p``).
    parameters
        Parameter overrides.
    t
        Time at which the rates are evaluated (s).
    iterations
        Most Gauss-Newton iterations.
    tolerance
        Converged where the largest rate is below ``tolerance`` (-) times the largest
        one met so far (at least 1).

    Returns
    -------
    numpy.ndarray
        The equilibrium state vector.
    """
    index = {name: i for i, name in enumerate(model.state_names)}
    for name in (*free, *balanced):
        if name not in index:
            raise ModelError("not a state of the model", f"equilibrium state {name!r}")
    free_index = [index[n] for n in free]
    balanced_index = [index[n] for n in balanced]
    p = model.parameter_vector(parameters)
    residual, jacobian = model.rate_functions(tuple(balanced_index))
    x = np.array(x0, float).copy()
    if not free_index:
        return x  # nothing to adjust: the state is taken as given
    scale = 1.0
    for _ in range(iterations):
        r = np.array(residual(t, x, p)).ravel()
        scale = max(scale, float(np.abs(r).max()))
        if np.abs(r).max() <= tolerance * scale:
            return x
        step, *_ = np.linalg.lstsq(np.array(jacobian(t, x, p))[:, free_index], -r, rcond=None)
        x[free_index] += step
    raise ModelError(f"no static equilibrium found (largest residual rate "
                     f"{np.abs(r).max():.3g})", "equilibrium")
