"""Regression tests of the output grid (one per fixed bug; see test_fixed_bugs.py)."""

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import ModelError
from bondlift.numerics.simulate import output_grid


def test_an_infinite_output_step_is_refused_instead_of_a_single_nan_time():
    # found in 0.1.0.dev0: output_grid(1.0, inf) returned [nan] (inf * 0), and a run with
    # ``dt_out = inf`` failed on "t_eval: output times must be increasing", an argument
    # it was never given. Fixed: dt_out must be positive and finite (ModelError naming
    # dt_out).
    with pytest.raises(ModelError, match="dt_out"):
        output_grid(1.0, np.inf)


def test_an_infinite_end_time_is_a_model_error_not_an_overflow():
    # found in 0.1.0.dev0: output_grid(inf, 0.1) raised OverflowError (int(inf)) from
    # numpy, which the command line reports as a crash. Fixed: ModelError naming t_end.
    with pytest.raises(ModelError, match="t_end"):
        output_grid(np.inf, 0.1)
    bg = BondGraph("decay")
    bg.add("j", "0")
    bg.add("spring", "C", stiffness=1.0)
    bg.add("damper", "R", resistance=1.0)
    bg.connect("j", "spring")
    bg.connect("j", "damper")
    with pytest.raises(ModelError, match="t_end"):
        simulate(compile_system(derive_equations(bg)), np.inf, 0.1)
