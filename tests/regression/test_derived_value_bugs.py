"""Regression: a lift value of absurd magnitude overflowed a derived default.

Found by the explorer's session (issue 14, "overflowing values"): ``link.length: 1e308 m``
passed the lift file's checks, then ``m L^2 / 12`` (the links' default inertia) raised
OverflowError inside ``design_parameters``: a traceback from the API, HTTP 500 from the
explorer. Fixed in ``io.liftfile.record_parameters``: a parameter, given or derived, that
is not a finite number is a ModelError naming it.
"""

import pytest

from bondlift.errors import ModelError
from bondlift.scissor.presets import load_preset
from bondlift.scissor.spec import design_parameters, with_overrides


def test_overflowing_derived_default_is_named():
    spec = with_overrides(load_preset("paper-2stage"), {"link.length": "1e308 m"})
    with pytest.raises(ModelError, match="link_inertia.*not a finite number"):
        design_parameters(spec)
