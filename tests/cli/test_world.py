"""``attentional world show|check``, run in-process through ``attentional.cli.main``."""

from __future__ import annotations

from pathlib import Path

import pytest

from attentional.cli import main
from tests.conftest import OPEN_5X5, WALLED_7X7

GOOD_SCENARIO = 'layout = "tiny.txt"\n\n[[moving]]\nkind = "patrol"\nstart = [2, 1]\nend = [2, 3]\n'


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    """Good and bad map and scenario files, one fault each."""
    texts = {
        "tiny.txt": OPEN_5X5,
        "walled.txt": WALLED_7X7,
        "good.toml": GOOD_SCENARIO,
        "symbol.txt": "A....\n..x..\n.....\n.....\nB...C\n",
        "ragged.txt": "A....\n.....\n...\n.....\nB...C\n",
        "missing.txt": "A....\n.....\n.....\n.....\nB....\n",
        "small.txt": "A.B.C\n",
        "empty.txt": "",
        "wall.toml": (
            'layout = "walled.txt"\n[[moving]]\nkind = "cells"\ncells = [[1, 3], [1, 2]]\n'
        ),
        "syntax.toml": 'layout = "tiny.txt"\n[[moving]\n',
        "huge.toml": (
            'layout = "tiny.txt"\n[[moving]]\nkind = "patrol"\nstart = [0, 1]\n'
            "end = [0, 100000000000]\n"
        ),
        "nomap.toml": 'layout = "nowhere.txt"\n',
    }
    for name, text in texts.items():
        (tmp_path / name).write_text(text)
    return {name: tmp_path / name for name in texts}


def run(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> tuple[int, str, str]:
    status = main([str(arg) for arg in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_check_good_files_exits_0(
    capsys: pytest.CaptureFixture[str], files: dict[str, Path]
) -> None:
    status, out, err = run(
        capsys, "world", "check", files["tiny.txt"], files["walled.txt"], files["good.toml"]
    )
    assert status == 0
    assert err == ""
    assert out.splitlines() == [
        f"{files['tiny.txt']}: ok",
        f"{files['walled.txt']}: ok",
        f"{files['good.toml']}: ok",
    ]


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("symbol.txt", ":2:3: unknown symbol 'x'"),
        ("ragged.txt", ":3:4: ragged rows"),
        ("missing.txt", ": missing terminal C"),
        ("small.txt", ": the layout is 5x1 (columns x rows)"),
        ("empty.txt", ": the layout is empty"),
        ("wall.toml", ":4:18: moving object 0: path cell [1, 2] goes through a wall"),
        ("syntax.toml", ":2:9: invalid TOML"),
        ("huge.toml", ":5:7: moving object 0: path cell [0, 100000000000] is off the 5x5 grid"),
        ("nomap.toml", ":1:10: layout 'nowhere.txt'"),
    ],
)
def test_check_a_bad_file_exits_2_with_one_line(
    capsys: pytest.CaptureFixture[str], files: dict[str, Path], name: str, expected: str
) -> None:
    status, out, err = run(capsys, "world", "check", files[name])
    assert status == 2
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"{files[name]}{expected}")
    assert "Traceback" not in err


def test_check_reports_one_line_per_bad_file(
    capsys: pytest.CaptureFixture[str], files: dict[str, Path], tmp_path: Path
) -> None:
    bad = [files["symbol.txt"], files["wall.toml"], tmp_path / "absent.txt", tmp_path]
    status, out, err = run(capsys, "world", "check", files["tiny.txt"], *bad, files["good.toml"])
    assert status == 2
    assert out.splitlines() == [f"{files['tiny.txt']}: ok", f"{files['good.toml']}: ok"]
    lines = err.splitlines()
    assert len(lines) == len(bad)
    for line, path in zip(lines, bad, strict=True):
        assert line.startswith(f"{path}:")
    assert lines[2] == f"{tmp_path / 'absent.txt'}: no such file"
    assert "Traceback" not in err


def test_check_missing_scenario_and_binary_layout(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    binary = tmp_path / "binary.txt"
    binary.write_bytes(b"\xff\xfe\x00A")
    status, _, err = run(capsys, "world", "check", tmp_path / "absent.toml", binary)
    assert status == 2
    lines = err.splitlines()
    assert lines[0] == f"{tmp_path / 'absent.toml'}: no such scenario file"
    assert lines[1].startswith(f"{binary}: cannot read the layout")
    assert len(lines) == 2


def test_check_shipped_fig2_file_is_ok(capsys: pytest.CaptureFixture[str]) -> None:
    import attentional

    fig2 = Path(attentional.__file__).parent / "data" / "layouts" / "fig2.txt"
    status, out, _ = run(capsys, "world", "check", fig2)
    assert status == 0
    assert out == f"{fig2}: ok\n"


def test_check_without_files_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = run(capsys, "world", "check")
    assert status == 2
    assert len(err.splitlines()) == 1
    assert "Missing argument" in err


def test_unknown_option_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = run(capsys, "world", "check", "--bogus")
    assert status == 2
    assert err.splitlines() == ["attentional world check: No such option: --bogus"]


def test_show_fig2(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(capsys, "world", "show", "--layout", "fig2", "--seed", "3")
    assert status == 0
    assert err == ""
    assert "fig2: 50x30, 4 Obj+, 4 Obj-" in out
    assert "shortest A->B 47, B->C 31, C->A 33, round trip A->B->C->A 111" in out
    assert len(out.splitlines()) >= 31  # 30 grid rows, the status line, the summary


def test_show_a_map_file_and_png(
    capsys: pytest.CaptureFixture[str], files: dict[str, Path], tmp_path: Path
) -> None:
    png = tmp_path / "out" / "tiny.png"
    status, out, _ = run(capsys, "world", "show", "--layout", files["tiny.txt"], "--png", png)
    assert status == 0
    assert "tiny: 5x5, 0 Obj+, 0 Obj-" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_show_a_scenario(capsys: pytest.CaptureFixture[str], files: dict[str, Path]) -> None:
    status, out, _ = run(capsys, "world", "show", "--scenario", files["good.toml"])
    assert status == 0
    assert "1 moving object;" in out


def test_show_a_bad_map_is_one_line(
    capsys: pytest.CaptureFixture[str], files: dict[str, Path]
) -> None:
    status, out, err = run(capsys, "world", "show", "--layout", files["symbol.txt"])
    assert status == 2
    assert out == ""
    assert err.splitlines() == [
        f"{files['symbol.txt']}:2:3: unknown symbol 'x'"
        " (known: '.' '#' '+' '-' 'A' 'B' 'C' 'W' 'F' 'H')"
    ]


def test_show_an_unknown_map_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = run(capsys, "world", "show", "--layout", "no-such-map")
    assert status == 2
    assert err.splitlines() == ["no-such-map: no such layout file (shipped layouts: fig2)"]


def test_a_layout_name_close_to_a_shipped_one_says_which(
    capsys: pytest.CaptureFixture[str],
) -> None:
    status, _, err = run(capsys, "world", "show", "--layout", "fig")
    assert status == 2
    assert err.splitlines() == [
        "fig: no such layout file (did you mean fig2? shipped layouts: fig2)"
    ]


def test_world_check_takes_a_shipped_layout_name(capsys):
    assert main(["world", "check", "fig2"]) == 0
    assert capsys.readouterr().out == "fig2: ok\n"


def test_version_prints_the_package_version(capsys):
    from attentional import __version__

    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"attentional {__version__}\n"


WELLS = "A.......B\n.........\n...#.....\n.........\n.........\nW...F...C\n"
"""A layout with the stations W (5, 0) and F (5, 4): A->W 5 moves, A->F 5 (king moves)."""
NEEDS_CONFIG = """\
[experiment]
layout = "wells.txt"

[world]
max_energy = 500

[[world.needs]]
name = "water"
station = "W"
capacity = 300
restore_rate = 50

[[world.needs]]
name = "food"
station = "F"
capacity = 400
move_cost = 2
reward = 5.0
"""


def test_show_draws_the_stations_and_names_their_distances(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    (tmp_path / "wells.txt").write_text(WELLS)
    png = tmp_path / "wells.png"
    layout = tmp_path / "wells.txt"
    status, out, err = run(capsys, "world", "show", "--layout", layout, "--png", png)
    assert (status, err) == (0, "")
    lines = out.splitlines()
    assert lines[1 + 5].startswith("5 W") and lines[1 + 5][2 + 4] == "F"
    assert "W a need's station  F a need's station" in out
    assert "round trip A->B->C->A 21, A->W 5, A->F 5" in out
    assert "needs" not in out.replace("a need's", "")  # no --config: no needs listed
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_show_with_a_config_lists_every_need_and_draws_its_world(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "wells.txt").write_text(WELLS)
    (tmp_path / "needs.toml").write_text(NEEDS_CONFIG)
    monkeypatch.chdir(tmp_path)  # experiment.layout is relative to where the command runs
    status, out, err = run(capsys, "world", "show", "--config", "needs.toml")
    assert (status, err) == (0, "")
    assert "energy  500 " in out and "water 300/300  food 400/400" in out
    assert "W water's station  F food's station" in out
    assert out.splitlines()[-4:] == [
        "needs, energy first:",
        "  energy  capacity 500, costs 1 a move (0 a stay), restores 100 a step on C",
        "  water   capacity 300, costs 1 a step and 0 more a move, restores 50 a step on W"
        " (reward 10)",
        "  food    capacity 400, costs 1 a step and 2 more a move, restores 100 a step on F"
        " (reward 5)",
    ]


def test_show_with_a_config_refuses_a_layout_without_its_stations_in_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "needs.toml").write_text(NEEDS_CONFIG)
    monkeypatch.chdir(tmp_path)
    status, out, err = run(capsys, "world", "show", "--config", "needs.toml", "--layout", "fig2")
    assert (status, out) == (2, "")
    assert err.splitlines() == [
        "fig2: world.needs[0] has its station at W, and the layout has no W"
    ]


def test_show_with_a_config_of_a_layout_per_seed_asks_for_one(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    text = NEEDS_CONFIG.replace('layout = "wells.txt"', 'layout = "generated:seed"')
    (tmp_path / "needs.toml").write_text(text)
    monkeypatch.chdir(tmp_path)
    status, out, err = run(capsys, "world", "show", "--config", "needs.toml")
    assert (status, out) == (2, "")
    assert err.splitlines() == [
        "--config: experiment.layout is generated:seed, a layout per seed: name one with --layout"
    ]
