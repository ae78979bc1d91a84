"""PhaseProgress: the phases of a command and their durations; nothing shown when quiet."""

from __future__ import annotations

from bondlift.cli.progress import PhaseProgress


def test_phases_are_recorded_in_order_and_quiet_shows_nothing(capsys):
    with PhaseProgress("lift", 30.0, quiet=True) as progress:
        for name in ("build", "compile", "solve"):
            progress.phase(name)
        progress(12.5)
        assert progress.detail == "t = 12.5/30 s"
        progress.phase("plots")
        progress.step(3, 10)
        assert progress.detail == "3/10"
    assert list(progress.durations) == ["starting", "build", "compile", "solve", "plots"]
    assert all(seconds >= 0 for seconds in progress.durations.values())
    assert capsys.readouterr().err == ""


def test_a_short_command_never_shows_the_line(capsys):
    with PhaseProgress("lift", delay=60.0) as progress:
        progress.phase("build")
    assert progress._progress is None
    assert capsys.readouterr().err == ""
