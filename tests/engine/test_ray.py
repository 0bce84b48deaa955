"""The Ray backend on a real local Ray head (2 CPUs, loopback only, token-protected).

The bytes of the local pool with the right token; one line and status 2 with a wrong or
missing one; no token left behind after the run, however it ends.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.engine.ray_head import LocalHead, start_head
from tests.engine.conftest import table_bytes, write_sweep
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

pytest.importorskip("ray")


@pytest.fixture(scope="module")
def local_head() -> Iterator[LocalHead]:
    """``ray start --head`` on 127.0.0.1 with 2 CPUs and a token of its own."""
    head = start_head(2)
    try:
        yield head
    finally:
        head.stop()


@pytest.fixture
def ray_head(local_head: LocalHead, monkeypatch: pytest.MonkeyPatch) -> tuple[str, int]:
    """The local head's address and keeper's process id, its token where Ray users keep one."""
    monkeypatch.setenv("RAY_AUTH_TOKEN_PATH", str(local_head.token_path))
    monkeypatch.delenv("RAY_AUTH_TOKEN", raising=False)
    monkeypatch.delenv("RAY_AUTH_MODE", raising=False)
    return local_head.address, local_head.keeper.pid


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
"""A forward-models run of 12 short sessions (3 worlds x 2 modes x 2 levels)."""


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

    assert len(files(local)) == 4 + 12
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


def test_a_killed_driver_leaves_no_ray_process_and_no_token_behind(
    tmp_path: Path, short_tmp: Path
) -> None:
    path = write_sweep(tmp_path, LONG_GRID, LONG_BASE)
    run = start_sweep(
        path, tmp_path / "out", "--backend", "ray", "--workers", "2", env=with_tmpdir(short_tmp)
    )
    mine: set[int] = set()

    def simulating() -> bool:
        mine.update(descendants(run.pid))
        return any(title(p).startswith("ray::simulate") for p in mine) or run.poll() is not None

    try:
        wait_for(simulating, 120, "a Ray simulation")
        assert run.poll() is None, run.communicate()[1]
        mine.update(descendants(run.pid))
        assert any("raylet" in title(p) for p in mine)
        [folder] = token_folders(short_tmp)  # the run's token, while it runs
        assert folder.stat().st_mode & 0o777 == 0o700
        assert (folder / "token").stat().st_mode & 0o777 == 0o600
        run.kill()
        run.wait(timeout=10)
        wait_for(lambda: not any(is_alive(p) for p in mine), 30, "every Ray process to end")
    finally:
        kill_all(mine | {run.pid})
    assert token_folders(short_tmp) == []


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


def test_a_local_head_has_a_private_random_token_removed_when_it_stops() -> None:
    heads = [start_head(1), start_head(1)]
    try:
        tokens = [head.token_path.read_text("ascii") for head in heads]
        for head, token in zip(heads, tokens, strict=True):
            assert len(token) == 64 and int(token, 16) >= 0  # 256 bits in hexadecimal
            assert head.folder.stat().st_mode & 0o777 == 0o700
            assert head.token_path.stat().st_mode & 0o777 == 0o600
            environ = Path(f"/proc/{head.keeper.pid}/environ").read_bytes().split(b"\0")
            assert b"RAY_AUTH_MODE=token" in environ
            assert f"RAY_AUTH_TOKEN_PATH={head.token_path}".encode() in environ
        assert tokens[0] != tokens[1]
    finally:
        for head in heads:
            head.stop()
    assert not any(head.folder.exists() for head in heads)


def _sweep_line(tmp_path: Path, address: str, **environ: str | None) -> tuple[int, str]:
    """A sweep on ``address`` in a new process with ``environ`` changed: status and stderr."""
    env = dict(os.environ)
    for name, value in environ.items():
        env.pop(name, None)
        if value is not None:
            env[name] = value
    run = start_sweep(
        write_sweep(tmp_path), tmp_path / "out", "--backend", "ray", "--address", address, env=env
    )
    err = run.communicate(timeout=120)[1]
    return run.returncode, err


NO_TOKEN = {"RAY_AUTH_TOKEN": None, "RAY_AUTH_TOKEN_PATH": None, "RAY_AUTH_MODE": None}


def test_a_wrong_token_is_one_line_naming_how_to_get_the_right_one(
    local_head: LocalHead, tmp_path: Path
) -> None:
    wrong = {**NO_TOKEN, "RAY_AUTH_TOKEN": "0" * 64}
    status, err = _sweep_line(tmp_path, local_head.address, **wrong)
    assert status == 2, err
    assert err.count("\n") == 1, err
    assert err.startswith(f"--address {local_head.address}: the cluster refused the token")
    assert "RAY_AUTH_TOKEN" in err and "'ray get-auth-token --generate'" in err
    assert not (tmp_path / "out" / "sweep.csv").exists()  # nothing ran


def test_no_token_at_all_is_one_line(local_head: LocalHead, tmp_path: Path) -> None:
    home = tmp_path / "home"  # no ~/.ray/auth_token there
    home.mkdir()
    status, err = _sweep_line(tmp_path, local_head.address, **NO_TOKEN, HOME=str(home))
    assert status == 2, err
    assert err.count("\n") == 1, err
    assert "no Ray token found (RAY_AUTH_TOKEN, RAY_AUTH_TOKEN_PATH, ~/.ray/auth_token)" in err
    assert "'ray get-auth-token --generate'" in err
    assert not (tmp_path / "out").exists()  # found out before the folder was made


def test_a_mode_other_than_token_is_refused_before_anything(
    local_head: LocalHead, tmp_path: Path
) -> None:
    token = str(local_head.token_path)
    environ = {**NO_TOKEN, "RAY_AUTH_MODE": "off", "RAY_AUTH_TOKEN_PATH": token}
    status, err = _sweep_line(tmp_path, local_head.address, **environ)
    assert status == 2, err
    assert err.count("\n") == 1, err
    assert "RAY_AUTH_MODE is 'off' here, and this package connects to Ray only with token" in err
    assert not (tmp_path / "out").exists()


def test_a_token_file_that_cannot_be_read_is_one_line(
    local_head: LocalHead, tmp_path: Path
) -> None:
    missing = tmp_path / "no_such_token"
    environ = {**NO_TOKEN, "RAY_AUTH_TOKEN_PATH": str(missing)}
    status, err = _sweep_line(tmp_path, local_head.address, **environ)
    assert status == 2, err
    assert err.count("\n") == 1, err
    assert f"RAY_AUTH_TOKEN_PATH={missing}: cannot read a token there" in err


def test_the_token_in_the_home_folder_is_found(local_head: LocalHead, tmp_path: Path) -> None:
    home = tmp_path / "home"
    (home / ".ray").mkdir(parents=True)
    (home / ".ray" / "auth_token").write_bytes(local_head.token_path.read_bytes())
    status, err = _sweep_line(tmp_path, local_head.address, **NO_TOKEN, HOME=str(home))
    assert status == 0, err
    assert (tmp_path / "out" / "sweep.csv").is_file()


def test_a_local_head_gives_the_bytes_of_the_local_pool_and_leaves_no_token(
    straight: Path, tmp_path: Path, short_tmp: Path
) -> None:
    run = start_sweep(
        write_sweep(tmp_path),
        tmp_path / "out",
        "--backend",
        "ray",
        "--workers",
        "2",
        env={**with_tmpdir(short_tmp), "RAY_AUTH_TOKEN": "a token of another cluster"},
    )
    err = run.communicate(timeout=300)[1]
    assert run.returncode == 0, err
    assert table_bytes(tmp_path / "out") == table_bytes(straight)
    assert token_folders(short_tmp) == []


def test_an_address_where_nothing_listens_is_one_line(tmp_path: Path) -> None:
    with socket.socket() as probe:  # a port that was free a moment ago
        probe.bind(("127.0.0.1", 0))
        address = f"127.0.0.1:{probe.getsockname()[1]}"
    status, err = _sweep_line(tmp_path, address, **{**NO_TOKEN, "RAY_AUTH_TOKEN": "0" * 64})
    assert status == 2, err
    assert err == (
        f"--address {address}: nothing answers there (Connection refused): start the cluster's"
        f" head there first ('ray start --head --port {address.split(':')[1]}'), or leave"
        " --address out for a head of its own\n"
    )
    assert not (tmp_path / "out").exists()


def test_a_dead_raylet_ends_the_run_in_one_line_and_a_rerun_resumes(
    tmp_path: Path, short_tmp: Path
) -> None:
    # Ray's own driver waited 60 s for its GCS, then ended with its C++ log lines only. (A
    # dead GCS is named the same way, "the GCS of the local Ray head died".)
    victim, named = "ray/raylet/raylet", "the raylet"
    path = write_sweep(tmp_path, LONG_GRID, LONG_BASE)
    out = tmp_path / "out"
    run = start_sweep(path, out, "--backend", "ray", "--workers", "2", env=with_tmpdir(short_tmp))
    mine: set[int] = set()

    def simulating() -> bool:
        mine.update(descendants(run.pid))
        return any(title(p).startswith("ray::simulate") for p in mine) or run.poll() is not None

    try:
        wait_for(simulating, 120, "a Ray simulation")
        assert run.poll() is None, run.communicate()[1]
        mine.update(descendants(run.pid))
        [target] = [p for p in mine if victim in title(p).split(" ")[0]]
        os.kill(target, signal.SIGKILL)
        began = time.monotonic()
        err = run.communicate(timeout=60)[1]
        took = time.monotonic() - began
    finally:
        kill_all({run.pid})
    assert (run.returncode, err) == (
        1,
        f"{out}: {named} of the local Ray head died; the finished simulations are kept:"
        " run the same command again to resume\n",
    )
    assert took < 20.0
    assert token_folders(short_tmp) == []  # the head's token is gone with it
    assert main(["sweep", str(path), "--out", str(out), "--workers", "2"]) == 0


def test_the_benchmark_on_ray_gives_the_bytes_of_the_local_pool(
    ray_head: tuple[str, int], tmp_path: Path
) -> None:
    # Worlds of a family per seed (generated:needs-2:seed): each worker draws the layout
    # and its needs' stations from the name; the records must be the local pool's.
    args = ["--simulations", "1", "--iterations", "400", "--families", "needs-2"]
    args += ["--rules", "attention,priority", "--set", "world.max_steps=150"]
    args += ["--set", "experiment.replicate_seed=1", "--set", "experiment.bootstrap_resamples=200"]
    args += ["--set", "benchmark.tune_shares=[0.5]"]
    local, ray = tmp_path / "local", tmp_path / "ray"
    assert main(["experiment", "benchmark", "--out", str(local), *args, "--workers", "2"]) == 0
    argv = ["experiment", "benchmark", "--out", str(ray), *args, "--backend", "ray"]
    assert main([*argv, "--address", ray_head[0]]) == 0
    names = ["leaderboard.md", "leaderboard.csv", "summary.json", "simulations.csv", "paired.csv"]
    names += sorted(f"simulations/{p.name}" for p in (local / "simulations").iterdir())
    assert len(names) == 5 + 16  # (2 rules + 1 share x 2 orders) x 2 levels x 2 worlds
    assert [
        name for name in names if (local / name).read_bytes() != (ray / name).read_bytes()
    ] == []
