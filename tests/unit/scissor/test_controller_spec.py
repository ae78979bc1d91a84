"""The controller section of the lift file: types, their keys, and what is refused."""

from __future__ import annotations

import pytest

from bondlift.errors import ModelError
from bondlift.scissor.presets import load_preset
from bondlift.scissor.spec import design_parameters, lift_from_dict, lift_to_dict, with_overrides

SCHEDULE = {"heights": ["3 m", 5], "kp": [300, "400 V/m"], "ti": [5, 5], "td": [0.1, 0.1]}


@pytest.fixture(scope="module")
def paper():
    return load_preset("paper-2stage")


def test_the_default_type_is_the_papers_pid(paper):
    assert paper.controller.type == "pid"


def test_a_schedule_is_read_with_units_and_round_trips(paper):
    spec = with_overrides(paper, {"controller.type": "scheduled_pid",
                                  "controller.schedule": SCHEDULE})
    assert spec.controller.schedule.heights == (3.0, 5.0)
    assert spec.controller.schedule.kp == (300.0, 400.0)
    assert lift_from_dict(lift_to_dict(spec)) == spec


def test_state_feedback_gains_are_model_parameters(paper):
    spec = with_overrides(paper, {"controller.type": "state_feedback", "controller.td": 0,
                                  "controller.velocity_gain": "2 V*s/m"})
    parameters = design_parameters(spec)
    assert parameters["velocity_gain"] == 2.0
    assert parameters["current_gain"] == 0.0
    assert "velocity_gain" not in design_parameters(paper)


@pytest.mark.parametrize(("overrides", "where", "message"), [
    ({"controller.type": "scheduled_pid"}, "controller.schedule", "needs its gain table"),
    ({"controller.schedule": SCHEDULE}, "controller.schedule", "only a scheduled_pid"),
    ({"controller.velocity_gain": 1.0}, "controller.velocity_gain", "state_feedback"),
    ({"controller.type": "state_feedback"}, "controller.td", "no derivative action"),
    ({"controller.type": "scheduled_pid", "controller.schedule": {**SCHEDULE, "td": None}},
     "controller.schedule.td", "exactly when"),
    ({"controller.type": "scheduled_pid",
      "controller.schedule": {**SCHEDULE, "heights": [5, 3]}}, "schedule.heights", "increase"),
    ({"controller.type": "fuzzy"}, "controller.type", "fuzzy"),
    ({"controller.anti_windup": "clamping", "controller.tracking_time": 1.0},
     "controller.tracking_time", "back_calculation only"),
])
def test_what_does_not_belong_is_refused_with_its_key(paper, overrides, where, message):
    with pytest.raises(ModelError, match=message) as caught:
        with_overrides(paper, overrides)
    assert where in str(caught.value.where)


def test_the_optimiser_refuses_a_scheduled_pid(paper):
    from bondlift.scissor.studies.tuning import tunable_gains

    spec = with_overrides(paper, {"controller.type": "scheduled_pid",
                                  "controller.schedule": SCHEDULE})
    with pytest.raises(ModelError, match="--method poles --schedule"):
        tunable_gains(spec)
    feedback = with_overrides(paper, {"controller.type": "state_feedback", "controller.td": 0})
    assert set(tunable_gains(feedback)) == {"controller.kp", "controller.ti"}
