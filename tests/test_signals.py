"""SIGTERM, SIGHUP and Ctrl-C stop every command with its cleanup: exit 143/129/130, a
one-line message, no ``.NAME.part`` file, no output, no worker left.

Real signals go to real child processes.  Each child sets its own signal
dispositions (``conftest.default_signals``, ``signal_child.py``), so these
tests hold when the suite runs with SIGINT ignored (``nohup``, ``cmd &``).
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import trimesh

from conftest import default_signals, subprocess_env
from pystipple.files import atomic, signals

CHILD = Path(__file__).with_name("signal_child.py")
STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGHUP: 129}
MESSAGE = {signal.SIGINT: "interrupted", signal.SIGTERM: "stopped by SIGTERM",
           signal.SIGHUP: "stopped by SIGHUP"}


@pytest.fixture(scope="module")
def ball(tmp_path_factory):
    path = tmp_path_factory.mktemp("mesh") / "ball.ply"
    trimesh.creation.icosphere(3).export(path)
    return path


def partial_files(folder):
    return sorted(p.name for p in Path(folder).rglob(".*") if p.name.endswith(".part")
                  or p.is_dir())


def wait_for(condition, seconds, proc):
    deadline = time.monotonic() + seconds
    while not condition():
        if proc.poll() is not None:
            raise AssertionError(f"the child ended first ({proc.returncode}): "
                                 f"{proc.stderr.read()}")
        if time.monotonic() > deadline:
            proc.kill()
            raise AssertionError("timed out waiting for the child")
        time.sleep(0.02)


def gone(pids, seconds=10):
    deadline = time.monotonic() + seconds
    while [p for p in pids if Path(f"/proc/{p}").exists()] and time.monotonic() < deadline:
        time.sleep(0.05)
    return [p for p in pids if Path(f"/proc/{p}").exists()] == []


def stop_while_writing(tmp_path, name, how, signum, argv):
    """Start ``pystipple ARGV`` paused inside the write of output NAME, send ``signum``;
    returns (process, its stderr, the temporary path it was writing, its descendants)."""
    ready = tmp_path / "ready"
    proc = subprocess.Popen([sys.executable, str(CHILD), name, str(ready), how, *map(str, argv)],
                            cwd=tmp_path, env=subprocess_env(), stderr=subprocess.PIPE,
                            text=True, preexec_fn=default_signals)
    wait_for(lambda: ready.exists() and ready.read_text(), 120, proc)
    tmp = Path(ready.read_text())
    assert tmp.exists()  # half written: the temporary file (or folder) is there
    children = signals.descendants(proc.pid)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    return proc, err, tmp, children


COMMANDS = {  # name of the output that pauses, the command line (inside tmp_path)
    "png": ("out.png", ["render", "{ball}", "-o", "out.png", "--size", "64"]),
    "svg": ("out.svg", ["render", "{ball}", "-o", "out.svg", "--size", "64"]),
    "pdf": ("out.pdf", ["render", "{ball}", "-o", "out.pdf", "--size", "64"]),
    "jpeg": ("out.jpg", ["render", "{ball}", "-o", "out.jpg", "--size", "64"]),
    "animate-folder": ("frames", ["animate", "{ball}", "-o", "frames", "--frames", "2",
                                  "--size", "32", "--no-progress"]),
    "animate-gif": ("out.gif", ["animate", "{ball}", "-o", "out.gif", "--frames", "2",
                                "--size", "32", "--no-progress"]),
    "texture": ("tex.png", ["texture", "-o", "tex.png", "--size", "16", "--tones", "2",
                             "--iterations", "1", "--no-progress"]),
    "batch": ("ball.png", ["batch", "{ball}", "--out", "out", "--workers", "1", "--size", "32",
                           "--no-progress"]),
}
CASES = [  # (command, how the write pauses, signal)
    ("png", "sleep", signal.SIGTERM), ("svg", "sleep", signal.SIGHUP),
    ("pdf", "sleep", signal.SIGTERM), ("jpeg", "sleep", signal.SIGINT),
    ("animate-folder", "sleep", signal.SIGTERM), ("animate-gif", "sleep", signal.SIGHUP),
    ("texture", "sleep", signal.SIGTERM), ("batch", "sleep", signal.SIGTERM),
    # The main thread stuck in C: the watchdog stops the process itself.
    ("png", "c-call", signal.SIGTERM), ("animate-folder", "c-call", signal.SIGHUP),
    ("batch", "c-call", signal.SIGTERM),
]


@pytest.mark.parametrize("command,how,signum", CASES,
                         ids=[f"{c}-{h}-{signal.Signals(s).name}" for c, h, s in CASES])
def test_a_signal_while_an_output_is_written_leaves_nothing(tmp_path, ball, command, how,
                                                            signum):
    name, argv = COMMANDS[command]
    argv = [a.format(ball=ball) for a in argv]
    proc, err, tmp, children = stop_while_writing(tmp_path, name, how, signum, argv)
    assert proc.returncode == STATUS[signum], err
    assert err.strip().splitlines()[-1] == f"pystipple {argv[0]}: {MESSAGE[signum]}"
    assert "Traceback" not in err
    assert not tmp.exists()
    folder = tmp.parent
    assert partial_files(folder) == []
    assert not (folder / name).exists()
    assert gone(children)  # the batch's workers (and the fork server) went with it
    if command == "batch":
        assert len(children) >= 2  # the worker and the process that forked it, at least
        # Unwound normally, the batch still writes its summary; a hard stop cannot.
        assert (folder / "batch.json").exists() == (how == "sleep")


def test_scene_init_stopped_while_writing_leaves_nothing(tmp_path):
    nibabel = pytest.importorskip("nibabel")
    labels = np.zeros((16, 16, 16), np.uint8)
    labels[4:12, 4:12, 4:12] = 1
    nibabel.save(nibabel.Nifti1Image(labels, np.eye(4)), str(tmp_path / "seg.nii.gz"))
    (tmp_path / "seg.txt").write_text("1 liver\n")
    proc, err, tmp, _ = stop_while_writing(
        tmp_path, "scene.toml", "sleep", signal.SIGTERM,
        ["scene", "init", "seg.nii.gz", "--labels", "seg.txt", "-o", "scene.toml"])
    assert proc.returncode == 143, err
    assert err.strip().splitlines()[-1] == "pystipple scene: stopped by SIGTERM"
    assert not tmp.exists() and not (tmp_path / "scene.toml").exists()
    assert partial_files(tmp_path) == []


def real_render(tmp_path, ball, out, *options):
    return subprocess.Popen([sys.executable, "-m", "pystipple", "render", str(ball), "-o",
                             str(out), "--no-progress", *options], env=subprocess_env(),
                            stderr=subprocess.PIPE, text=True, preexec_fn=default_signals)


def test_sigterm_stops_a_16384_px_png_render(tmp_path, ball):
    out = tmp_path / "big.png"
    proc = real_render(tmp_path, ball, out, "--size", "16384")
    wait_for(lambda: any(p.name.endswith(".part") for p in tmp_path.iterdir()), 120, proc)
    time.sleep(0.3)  # into the tiles
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert err.strip().splitlines()[-1] == "pystipple render: stopped by SIGTERM"
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "cache") == []  # the private cache may keep the terms


def test_sighup_stops_a_large_vector_export(tmp_path, ball):
    out = tmp_path / "big.svg"
    proc = real_render(tmp_path, ball, out, "--size", "8192")
    time.sleep(3.0)  # started, drawing its passes (the whole export takes over 10 s)
    assert proc.poll() is None
    proc.send_signal(signal.SIGHUP)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 129, err
    assert err.strip().splitlines()[-1] == "pystipple render: stopped by SIGHUP"
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "cache") == []  # the private cache may keep the terms


def test_an_ignored_signal_stays_ignored(tmp_path, ball):
    """``nohup`` ignores SIGHUP: the render goes on and writes its output."""
    out = tmp_path / "out.png"
    proc = subprocess.Popen(
        [sys.executable, "-c", "import signal, sys; signal.signal(signal.SIGHUP, signal.SIG_IGN); "
         "from pystipple.cli import main; sys.exit(main(sys.argv[1:]))",
         "render", str(ball), "-o", str(out), "--size", "2048", "--no-progress"],
        env=subprocess_env(), stderr=subprocess.PIPE, text=True)
    wait_for(lambda: any(p.name.endswith(".part") for p in tmp_path.iterdir()), 120, proc)
    proc.send_signal(signal.SIGHUP)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert out.is_file() and partial_files(tmp_path) == []


def test_stop_on_signals_raises_in_the_main_thread_and_restores_handlers():
    before = {s: signal.getsignal(s) for s in signals.STOP_SIGNALS}
    wakeup = signal.set_wakeup_fd(-1)
    signal.set_wakeup_fd(wakeup)
    with pytest.raises(signals.Stopped) as caught:
        with signals.stop_on_signals("test"):
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)  # the handler interrupts the wait
    assert caught.value.signum == signal.SIGTERM
    assert isinstance(caught.value, KeyboardInterrupt)  # unwinds wherever Ctrl-C does
    assert signals.exit_status(caught.value) == 143
    assert signals.exit_status(KeyboardInterrupt()) == 130
    assert {s: signal.getsignal(s) for s in signals.STOP_SIGNALS} == before
    assert signal.set_wakeup_fd(wakeup) == wakeup  # restored too


def test_stop_on_signals_leaves_an_ignored_signal_ignored():
    old = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        with signals.stop_on_signals("test"):
            assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGHUP)
            time.sleep(0.1)  # nothing is raised
            assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGHUP, old)


def test_unfinished_outputs_are_recorded_until_renamed_or_removed(tmp_path):
    with atomic.atomic_output(tmp_path / "a.png") as tmp:
        assert str(tmp) in atomic.unfinished_outputs()
        tmp.write_bytes(b"x")
    assert str(tmp) not in atomic.unfinished_outputs() and (tmp_path / "a.png").exists()
    with atomic.atomic_folder(tmp_path / "frames") as staging:
        (staging / "frame_0000.png").write_bytes(b"x")
        assert str(staging) in atomic.unfinished_outputs()
        atomic.remove_unfinished_outputs()  # as a hard stop does
        assert not staging.exists() and atomic.unfinished_outputs() == []
        staging.mkdir()  # let the block finish cleanly
    assert partial_files(tmp_path) == []
