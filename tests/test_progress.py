"""``antpath.progress``: the progress bar, silent when quiet or not on a terminal."""

from __future__ import annotations

from antpath.progress import Progress, progress_enabled


def test_progress_is_quiet_when_not_a_terminal(capsys):
    assert not progress_enabled(quiet=True)

    class Tty:
        def isatty(self):
            return True
    assert progress_enabled(stream=Tty())
    assert not progress_enabled(quiet=True, stream=Tty())
    # pytest captures stderr, which is no terminal: nothing is drawn
    with Progress(3, "x") as bar:
        bar.colony_callback()({"iteration": 1, "iterations": 3, "best_cost": 1.0})
        bar.advance(3)
    assert capsys.readouterr().err == ""
