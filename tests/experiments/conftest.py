"""Small experiment runs shared by the end-to-end tests.

Each run is made once per test session, even under ``pytest -n 2``: the
folders live in the directory that all xdist workers share, and a file lock
makes the second worker that asks for a run wait for the first one's result
instead of repeating it.
"""

from __future__ import annotations

import fcntl
import os
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.engine.run import EngineRun
from attentional.experiments.fig3 import run_fig3
from attentional.experiments.forward_models import run_forward_models
from attentional.sessions.config import ExperimentConfig, load_config

SIMULATIONS = 3
ITERATIONS = 20_000
SMALL = ["--simulations", str(SIMULATIONS), "--iterations", str(ITERATIONS)]
"""3 simulations, maps trained for 20K iterations (snapshots 5K, 10K, 15K)."""

LEVELS = [5_000, 10_000, 15_000, 20_000, "exact"]

RESULT_FILES = (
    "config.toml",
    "simulations.csv",
    "summary.json",
    "trace.npz",
    "fig3.png",
    "collisions.png",
    "trajectory.png",
    "attention.png",
    "value_maps.png",
)


FM_OVERRIDES = [
    "world.max_steps=300",
    "experiment.experience_levels=[350, 0, 40]",
    'experiment.fm_modes=["attention", "none"]',
]
"""A small forward-models experiment: sessions of at most 300 steps, 350 of experience
(more than a session: the chain starts its world again), listed out of order."""

FM_SMALL = [
    "--simulations",
    "2",
    "--iterations",
    "400",
    *(word for override in FM_OVERRIDES for word in ("--set", override)),
]
"""2 simulations, maps of 400 updates; 3 worlds x 2 modes x 3 levels: 36 sessions."""

FM_POINTS = 18
"""The grid points of ``FM_SMALL``."""


def fm_config() -> ExperimentConfig:
    """The configuration that ``forward-models FM_SMALL`` resolves to."""
    return load_config(
        None,
        [
            "experiment.simulations=2",
            "training.iterations=400",
            "training.snapshots=[100, 200, 300]",
            *FM_OVERRIDES,
        ],
    )


def small_config() -> ExperimentConfig:
    """The configuration that ``fig3 SMALL`` resolves to."""
    return load_config(
        None,
        [
            f"experiment.simulations={SIMULATIONS}",
            f"training.iterations={ITERATIONS}",
            "training.snapshots=[5000, 10000, 15000]",
        ],
    )


class SharedRuns:
    """Result folders made at most once per session, whichever worker asks first."""

    def __init__(self, root: Path) -> None:
        self.root = root

    def get(self, name: str, build: Callable[[Path], None]) -> Path:
        folder = self.root / name
        done = self.root / f"{name}.done"
        with (self.root / f"{name}.lock").open("w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            if not done.exists():
                shutil.rmtree(folder, ignore_errors=True)
                build(folder)
                done.touch()
        return folder


@pytest.fixture(scope="session")
def shared_runs(tmp_path_factory: pytest.TempPathFactory) -> SharedRuns:
    base = tmp_path_factory.getbasetemp()
    root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    root = root / "experiment-runs"
    root.mkdir(exist_ok=True)
    return SharedRuns(root)


def experiment_cli(command: str, args: list[str], workers: int) -> Callable[[Path], None]:
    """A shared run's builder: ``attentional experiment COMMAND --out FOLDER ARGS --workers N``."""

    def build(folder: Path) -> None:
        argv = ["experiment", command, "--out", str(folder), *args, "--workers", str(workers)]
        assert main(argv) == 0

    return build


def _fig3_cli(workers: int) -> Callable[[Path], None]:
    return experiment_cli("fig3", SMALL, workers)


@pytest.fixture(scope="session")
def fig3_one_worker(shared_runs: SharedRuns) -> Path:
    """``attentional experiment fig3`` straight through with 1 worker."""
    return shared_runs.get("fig3-1", _fig3_cli(1))


@pytest.fixture(scope="session")
def fig3_two_workers(shared_runs: SharedRuns) -> Path:
    """The same command with 2 workers."""
    return shared_runs.get("fig3-2", _fig3_cli(2))


@pytest.fixture(scope="session")
def fig3_resumed(shared_runs: SharedRuns) -> Path:
    """Stopped after 2 sessions (run in 2 processes), then resumed by the same command.

    The third session's record is left half-written in its temporary file, as by a
    writer killed mid-file: it must be removed and the session redone.
    """

    def build(folder: Path) -> None:
        # Level by level: 2 of the 3 simulations of 5000 iterations, in 2 processes.
        assert run_fig3(small_config(), folder, EngineRun(2, show_progress=False, limit=2)) is None
        records = sorted(p.name for p in (folder / "simulations").glob("sim-*.json"))
        assert records == ["sim-00000-00000.json", "sim-00000-00001.json"]
        assert not (folder / "summary.json").exists()
        half = folder / "simulations" / ".sim-00000-00002.json.x7k2m9q4.tmp"
        half.write_text('{"fingerprint": "', "utf-8")
        _fig3_cli(1)(folder)
        assert not half.exists()

    return shared_runs.get("fig3-resumed", build)


def _fm_cli(workers: int) -> Callable[[Path], None]:
    return experiment_cli("forward-models", FM_SMALL, workers)


@pytest.fixture(scope="session")
def fm_one_worker(shared_runs: SharedRuns) -> Path:
    """``attentional experiment forward-models`` straight through with 1 worker."""
    return shared_runs.get("fm-1", _fm_cli(1))


@pytest.fixture(scope="session")
def fm_two_workers(shared_runs: SharedRuns) -> Path:
    """The same command with 2 workers."""
    return shared_runs.get("fm-2", _fm_cli(2))


@pytest.fixture(scope="session")
def fm_resumed(shared_runs: SharedRuns) -> Path:
    """Stopped after 5 sessions (run in 2 processes), then resumed by the same command."""

    def build(folder: Path) -> None:
        run = EngineRun(2, show_progress=False, limit=5)
        assert run_forward_models(fm_config(), folder, run) is None
        records = sorted(p.name for p in (folder / "simulations").glob("sim-*.json"))
        assert len(records) == 5
        assert not (folder / "summary.json").exists()
        _fm_cli(1)(folder)

    return shared_runs.get("fm-resumed", build)
