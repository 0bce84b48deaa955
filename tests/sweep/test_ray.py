"""The Ray backend on a real local Ray head (2 CPUs, loopback only): the bytes of the local one."""

from __future__ import annotations

import json
import os
import signal
from collections.abc import Iterator
from pathlib import Path

import pytest

from attentional.cli import main
from tests.experiments.runs import is_alive, kill_all, wait_for
from tests.sweep.conftest import table_bytes, write_sweep
from tests.sweep.processes import LONG_BASE, LONG_GRID, descendants, start_sweep, title

pytest.importorskip("ray")


@pytest.fixture(scope="module")
def ray_head() -> Iterator[tuple[str, int]]:
    """``ray start --head`` on 127.0.0.1 with 2 CPUs: its address and process id."""
    from attentional.experiments.sweep.ray_backend import _start_head, _stop_head

    head, address = _start_head(2)
    try:
        yield address, head.pid
    finally:
        _stop_head(head)


def test_ray_gives_the_bytes_of_the_local_pool(
    ray_head: tuple[str, int], straight: Path, tmp_path: Path
) -> None:
    path = write_sweep(tmp_path)
    out = tmp_path / "out"
    argv = ["sweep", str(path), "--out", str(out), "--backend", "ray", "--address", ray_head[0]]
    assert main(argv) == 0
    assert table_bytes(out) == table_bytes(straight)
    assert not (out / "value_maps").exists()  # the sets went through the object store


FM_FLAGS = ["--simulations", "1", "--iterations", "400", "--set", "world.max_steps=200"]
FM_FLAGS += ["--set", "experiment.experience_levels=[0, 30]"]
FM_FLAGS += ["--set", 'experiment.fm_modes=["none", "attention"]']
"""A forward-models run of 8 short sessions (2 worlds x 2 modes x 2 levels)."""


def test_forward_models_on_ray_give_the_bytes_of_the_local_pool(
    ray_head: tuple[str, int], tmp_path: Path
) -> None:
    local, ray = tmp_path / "local", tmp_path / "ray"
    command = ["experiment", "forward-models", *FM_FLAGS]
    assert main([*command, "--out", str(local), "--workers", "1"]) == 0
    assert main([*command, "--out", str(ray), "--backend", "ray", "--address", ray_head[0]]) == 0

    def files(out: Path) -> dict[str, bytes]:
        names = ["summary.json", "forward_models.md", "forward_models.png", "config.toml"]
        found = {name: (out / name).read_bytes() for name in names}
        for record in sorted((out / "simulations").glob("sim-*.json")):
            found[record.name] = record.read_bytes()
        return found

    assert len(files(local)) == 4 + 8
    assert files(ray) == files(local)
    sums = [json.loads((out / "provenance.json").read_text("utf-8")) for out in (local, ray)]
    assert sums[0]["value_maps"] == sums[1]["value_maps"]  # the command names its --out


def test_a_killed_ray_worker_costs_only_its_simulation(
    ray_head: tuple[str, int], tmp_path: Path
) -> None:
    path = write_sweep(tmp_path, LONG_GRID, LONG_BASE)
    local = tmp_path / "local"
    assert main(["sweep", str(path), "--out", str(local), "--workers", "2"]) == 0
    out = tmp_path / "ray"
    run = start_sweep(path, out, "--backend", "ray", "--address", ray_head[0])

    def simulating() -> set[int]:
        return {p for p in descendants(ray_head[1]) if title(p).startswith("ray::simulate")}

    try:
        wait_for(lambda: bool(simulating()) or run.poll() is not None, 120, "a simulation")
        victims = simulating()
        assert victims, run.communicate()[1]
        os.kill(min(victims), signal.SIGKILL)
        err = run.communicate(timeout=180)[1]
    finally:
        kill_all({run.pid})
    assert run.returncode == 0, err
    assert table_bytes(out) == table_bytes(local)


def test_a_killed_driver_leaves_no_ray_process_behind(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, LONG_GRID, LONG_BASE)
    run = start_sweep(path, tmp_path / "out", "--backend", "ray", "--workers", "2")
    mine: set[int] = set()

    def simulating() -> bool:
        mine.update(descendants(run.pid))
        return any(title(p).startswith("ray::simulate") for p in mine) or run.poll() is not None

    try:
        wait_for(simulating, 120, "a Ray simulation")
        assert run.poll() is None, run.communicate()[1]
        mine.update(descendants(run.pid))
        assert any("raylet" in title(p) for p in mine)
        run.kill()
        run.wait(timeout=10)
        wait_for(lambda: not any(is_alive(p) for p in mine), 30, "every Ray process to end")
    finally:
        kill_all(mine | {run.pid})


def test_the_comparison_on_ray_gives_the_bytes_of_the_local_pool(
    ray_head: tuple[str, int], tmp_path: Path
) -> None:
    from tests.agent.conftest import LANE

    layout = tmp_path / "lane.txt"
    layout.write_text(LANE, encoding="utf-8")
    args = ["--simulations", "2", "--iterations", "400", "--rules", "attention,joint"]
    args += ["--set", f'experiment.layout="{layout}"', "--set", "world.max_steps=200"]
    args += ["--set", "compare.generated_layouts=0", "--set", "compare.timing_simulations=1"]
    args += ["--set", "experiment.bootstrap_resamples=200"]
    local, ray = tmp_path / "local", tmp_path / "ray"
    assert main(["experiment", "compare", "--out", str(local), *args, "--workers", "2"]) == 0
    argv = ["experiment", "compare", "--out", str(ray), *args, "--backend", "ray"]
    assert main([*argv, "--address", ray_head[0]]) == 0
    names = ["compare.csv", "summary.json", "simulations.csv", "compare.md", "compare.png"]
    names += sorted(f"simulations/{p.name}" for p in (local / "simulations").iterdir())
    assert [
        name for name in names if (local / name).read_bytes() != (ray / name).read_bytes()
    ] == []
    assert not (ray / "value_maps").exists()  # the exact set made here went to the object store
