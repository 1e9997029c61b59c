"""Progress bars: nothing for short work, redrawn in place on a terminal, plain lines now and
then elsewhere; the texture bar counts tone levels, not annealing moves."""

import io

import pytest

from pystipple.files import progress
from pystipple.files.progress import progress_bar


class Terminal(io.StringIO):
    def isatty(self):
        return True


class Clock:
    """A stand-in for the bar's clock, moved by hand."""

    def __init__(self, bar):
        self.now = bar.start_t
        bar._time = lambda: self.now


def run(stream, steps, seconds_per_step, **options):
    bar = progress_bar(total=steps, desc="work", unit="step", file=stream, **options)
    clock = Clock(bar)
    for _ in range(steps):
        clock.now += seconds_per_step
        bar.update(1)
    bar.close()
    return stream.getvalue()


@pytest.mark.parametrize("stream", [Terminal(), io.StringIO()], ids=["terminal", "log"])
def test_work_under_a_second_shows_no_bar(stream):
    assert run(stream, 10, 0.05) == ""


def test_a_postfix_before_the_delay_draws_nothing():
    stream = Terminal()
    bar = progress_bar(total=4, desc="work", unit="step", file=stream)
    bar.set_postfix_str("reading", refresh=True)
    bar.close()
    assert stream.getvalue() == ""


def test_on_a_terminal_longer_work_is_redrawn_in_place():
    out = run(Terminal(), 20, 0.2)
    assert "work:" in out and "\r" in out


def test_off_a_terminal_a_line_now_and_then_without_carriage_returns():
    # 120 steps of 1 s: a line at most every LOG_INTERVAL_S seconds, each one whole
    out = run(io.StringIO(), 120, 1.0, leave=True)
    lines = out.splitlines()
    assert "\r" not in out
    assert 120 / progress.LOG_INTERVAL_S - 1 <= len(lines) <= 120 / progress.LOG_INTERVAL_S + 1
    assert all(line.startswith("work:") for line in lines)
    assert lines[-1].startswith("work: 100%")


def test_the_texture_bar_counts_tone_levels(monkeypatch):
    from pystipple.texture import synthesis

    seen = []

    def recording_bar(**options):
        bar = progress_bar(file=io.StringIO(), **options)
        seen.append(bar)
        return bar

    monkeypatch.setattr(progress, "progress_bar", recording_bar)
    synthesis.self_similar(8, 4, seed=1, restarts=0)
    (bar,) = seen
    assert bar.total == 3  # tones - 1 levels, not 200 * 8 * 8 * 3 moves
    assert bar.n == pytest.approx(3, abs=0.05)


def test_a_disabled_bar_takes_postfixes_and_prints_nothing():
    stream = Terminal()
    bar = progress_bar(total=2, desc="work", unit="step", file=stream, disable=True)
    bar.set_postfix_str("reading", refresh=True)
    bar.update(2)
    bar.close()
    assert stream.getvalue() == ""


def test_disable_none_means_a_terminal_only():
    log, terminal = io.StringIO(), Terminal()
    assert progress_bar(total=1, desc="w", unit="s", file=log, disable=None).disable
    assert not progress_bar(total=1, desc="w", unit="s", file=terminal, disable=None).disable
