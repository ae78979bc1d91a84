"""Coordinate partitioning: which momenta an ideal closed loop leaves independent.

Ideal constraints hold flows ``c(x, t) = r(t)`` that are affine in the momenta of the
bodies they join (a flow is a momentum over an inertia, carried through configuration
dependent moduli). ``C = dc/dx`` restricted to those momenta is the constraint Jacobian
at velocity level. Choosing as many *dependent* momenta as there are constraints, with
``C_D`` invertible, leaves the others *independent*: the ODE integrates only those and
recovers ``x_D = -C_D^{-1} (c(x_I) - r)`` exactly in the right-hand side (Wehage and
Haug's generalized coordinate partitioning, at velocity level). For a single-degree-of-
freedom mechanism one momentum remains, whatever the number of bodies.

The choice is made numerically, once, at the initial configuration: QR with column
pivoting picks the best-conditioned set. States named in ``prefer`` are kept
independent when the others suffice (like Modelica's ``stateSelect = prefer``): the
driven body's momentum is the natural choice and stays regular over the whole motion.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

RANK_TOLERANCE = 1e-9  # |R_kk| / |R_00| below this counts as rank deficient
CONDITION_LIMIT = 1e8  # cond(C_D) above this: the recovered momenta lose 8 digits or more


@dataclass(frozen=True)
class Partition:
    """Dependent and independent states of a constrained system.

    Attributes
    ----------
    dependent
        Indices (into the full state vector) of the states recovered from the constraints.
    independent
        Indices of the states integrated, in the original order.
    condition
        Condition number of ``C_D`` at the configuration where the choice was made.
    configuration
        That configuration: the full state vector (SI), or ``None`` before it is recorded.
    parameters
        The parameter vector it was chosen for, or ``None``.
    """

    dependent: tuple[int, ...]
    independent: tuple[int, ...]
    condition: float
    configuration: tuple[float, ...] | None = None
    parameters: tuple[float, ...] | None = None

    def chosen_at(self, configuration: np.ndarray, parameters: np.ndarray) -> Partition:
        """The same partition, recording where it was chosen."""
        return replace(self, configuration=tuple(float(v) for v in configuration),
                       parameters=tuple(float(v) for v in parameters))

    def condition_at(self, jacobian: np.ndarray) -> float:
        """Condition number of ``C_D`` for the constraint Jacobian ``jacobian`` (another
        configuration or design); ``inf`` where ``C_D`` is singular there."""
        block = jacobian[:, list(self.dependent)]
        if not np.all(np.isfinite(block)):
            return float("inf")
        return float(np.linalg.cond(block))


def choose_partition(jacobian: np.ndarray, candidates: Sequence[int], state_count: int,
                     prefer: Sequence[int] = ()) -> Partition | None:
    """Choose the dependent states among ``candidates``.

    Parameters
    ----------
    jacobian
        ``dc/dx`` at the initial configuration, shape (constraints, states).
    candidates
        Indices of the states the constraints are affine in (momenta).
    state_count
        Length of the full state vector.
    prefer
        Indices to keep independent if the remaining candidates have full rank.

    Returns
    -------
    Partition or None
        ``None`` where the constraints are redundant (rank below their number) or the
        candidates cannot absorb them: the caller keeps every state and the multipliers.
    """
    constraints = jacobian.shape[0]
    if constraints == 0 or len(candidates) < constraints:
        return None
    preferred = [c for c in candidates if c in set(prefer)]
    others = [c for c in candidates if c not in set(prefer)]
    for pool in ([others, *([candidates] if preferred else [])] if others else [candidates]):
        chosen = _pivoted_columns(jacobian, pool, constraints)
        if chosen is not None:
            block = jacobian[:, chosen]
            dependent = tuple(sorted(chosen))
            independent = tuple(i for i in range(state_count) if i not in set(chosen))
            return Partition(dependent, independent, float(np.linalg.cond(block)))
    return None


def _pivoted_columns(jacobian: np.ndarray, pool: Sequence[int], count: int) -> list[int] | None:
    if len(pool) < count:
        return None
    import scipy.linalg  # 0.2 s to import: only models with ideal constraints need it

    block = jacobian[:, list(pool)]
    scale = np.abs(block).max(axis=0)
    scale[scale == 0] = 1.0
    _, r, order = scipy.linalg.qr(block / scale, mode="economic", pivoting=True)
    diagonal = np.abs(np.diag(r))
    if len(diagonal) < count or diagonal[0] == 0 or \
            diagonal[count - 1] <= RANK_TOLERANCE * diagonal[0]:
        return None
    return [pool[k] for k in order[:count]]
