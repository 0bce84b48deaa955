"""No process of a run outlives it: the driver killed (SIGKILL) or stopped (SIGTERM, Ctrl-C)."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.engine import backends
from attentional.engine import workers as worker_module
from attentional.engine.folder import ResultsFolder
from tests.experiments.runs import QUICK, children, is_alive, kill_all, start, wait_for

INTERRUPTED = "attentional: interrupted: run the same command again to resume\n"

LONG = ["--simulations", "6", "--iterations", "400", "--set", "world.max_steps=2000"]
"""Six simulations on 2 workers: many seconds of work, killed long before the end."""


def _started_with_workers(out: Path) -> tuple[subprocess.Popen[str], set[int]]:
    run = start(out, *LONG, "--workers", "2")
    wait_for(lambda: len(children(run.pid)) == 2 or run.poll() is not None, 120, "2 workers")
    workers = children(run.pid)
    assert len(workers) == 2, run.communicate()[1]
    return run, workers


@pytest.mark.parametrize("signum", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_no_worker_outlives_the_driver(signum: int, tmp_path: Path) -> None:
    out = tmp_path / "run"
    run, workers = _started_with_workers(out)
    try:
        run.send_signal(signum)
        err = run.communicate(timeout=30)[1]
        wait_for(lambda: not any(is_alive(pid) for pid in workers), 5, "the workers to end")
    finally:
        kill_all(workers)
    with ResultsFolder(out, "fig3"):  # the dead run's lock is free
        pass
    if signum == signal.SIGTERM:  # handled as Ctrl-C is
        assert run.returncode == 143
        assert err == INTERRUPTED


def test_ctrl_c_stops_every_process_with_one_line(tmp_path: Path) -> None:
    run, workers = _started_with_workers(tmp_path / "run")
    try:
        os.killpg(run.pid, signal.SIGINT)  # as a terminal does
        _, err = run.communicate(timeout=30)
        wait_for(lambda: not any(is_alive(pid) for pid in workers), 5, "the workers to end")
    finally:
        kill_all(workers)
    assert run.returncode == 130
    assert err == INTERRUPTED


def _interrupt(*args: object) -> dict[str, object]:
    raise KeyboardInterrupt


def _die(out: object, job: backends.Job) -> dict[str, object]:
    if job.task.simulation == 1:  # every time: the pool is started again, then the run stops
        os.kill(os.getpid(), signal.SIGKILL)
    time.sleep(0.5)
    return {"simulation": job.task.simulation}


def test_ctrl_c_in_process_is_one_line_and_status_130(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(backends, "simulate", _interrupt)  # one worker: in this process
    capsys.readouterr()
    argv = ["experiment", "fig3", "--out", str(tmp_path / "run"), "--workers", "1", *QUICK]
    assert main(argv) == 130
    assert capsys.readouterr().err == INTERRUPTED


def test_a_killed_worker_is_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(backends, "_simulate", _die)
    out = tmp_path / "run"
    capsys.readouterr()
    argv = ["experiment", "fig3", "--out", str(out), "--simulations", "3", "--workers", "2"]
    assert main([*argv, *QUICK]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith(f"{out}: a worker process died"), err
    assert err.endswith("run the same command again to resume\n"), err


def test_a_worker_without_a_parent_death_signal_still_ends_with_its_parent(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Where prctl is missing, the worker's thread that watches its parent ends it.
    monkeypatch.setattr(worker_module, "_set_parent_death_signal", lambda signum: None)
    read, write = os.pipe()
    middle = os.fork()
    if middle == 0:  # the run
        run = os.getpid()  # read before the fork: the run may be gone when its worker starts
        worker = os.fork()
        if worker == 0:  # its worker
            worker_module._die_with_parent(run)
            time.sleep(30)
            os._exit(0)
        os.write(write, f"{worker}\n".encode("ascii"))
        os._exit(0)  # the run dies; the worker is left without it
    os.close(write)
    os.waitpid(middle, 0)
    worker = int(os.read(read, 32).decode("ascii"))
    os.close(read)
    try:
        wait_for(lambda: not is_alive(worker), 5, "the worker to end")
    finally:
        kill_all({worker})
