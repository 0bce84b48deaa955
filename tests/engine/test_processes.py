"""No process of a sweep outlives its driver, killed (SIGKILL) or stopped (SIGTERM)."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

from tests.engine.conftest import write_sweep
from tests.engine.processes import (
    LONG_BASE,
    LONG_GRID,
    descendants,
    start_sweep,
    title,
    token_folders,
    with_tmpdir,
)
from tests.experiments.runs import is_alive, kill_all, wait_for

INTERRUPTED = "attentional: interrupted: run the same command again to resume\n"


def _stopped(
    tmp_path: Path, signum: int, *flags: str, busy: str, env: dict[str, str] | None = None
) -> tuple[int, str]:
    """Start a sweep, wait for a process whose title holds ``busy``, send ``signum``."""
    path = write_sweep(tmp_path, LONG_GRID, LONG_BASE)
    run = start_sweep(path, tmp_path / "out", *flags, env=env)
    mine: set[int] = set()

    def working() -> bool:
        mine.update(descendants(run.pid))
        return any(busy in title(p) for p in mine) or run.poll() is not None

    try:
        wait_for(working, 120, f"a process {busy!r}")
        assert run.poll() is None, run.communicate()[1]
        run.send_signal(signum)
        err = run.communicate(timeout=120)[1]
        wait_for(lambda: not any(is_alive(p) for p in mine), 60, "every process to end")
    finally:
        kill_all(mine | {run.pid})
    return run.returncode, err


@pytest.mark.parametrize("signum", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_no_local_worker_outlives_the_driver(signum: int, tmp_path: Path) -> None:
    # Two forked workers: the driver's children that are not the driver itself.
    status, err = _stopped(tmp_path, signum, "--workers", "2", busy="attentional.cli")
    if signum == signal.SIGTERM:
        assert status == 143, err
        assert err == INTERRUPTED


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_stopped_ray_driver_stops_its_ray_and_removes_its_token(
    signum: int, tmp_path: Path, short_tmp: Path
) -> None:
    pytest.importorskip("ray")
    status, err = _stopped(
        tmp_path,
        signum,
        "--backend",
        "ray",
        "--workers",
        "2",
        busy="ray::simulate",
        env=with_tmpdir(short_tmp),
    )
    assert status == 128 + signum, err
    assert err == INTERRUPTED
    assert token_folders(short_tmp) == []
