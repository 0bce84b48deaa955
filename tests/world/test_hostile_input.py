"""Hostile input to the world's readers and commands: one line on stderr, exit status 2.

Each case failed before the readers were bounded: it read without limit, gave a
traceback, named the wrong cause, or accepted what it should refuse.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest
import tomli_w
from hypothesis import given, settings
from hypothesis import strategies as st

from attentional.cli import main
from attentional.errors import InputError
from attentional.world.config import WorldConfig
from attentional.world.env import GridWorldEnv
from attentional.world.layout import load_layout
from attentional.world.scenario import load_scenario, parse_scenario
from tests.conftest import OPEN_5X5


def refused(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> str:
    """Run the CLI in-process; assert exit 2 and one line on stderr; return that line."""
    capsys.readouterr()
    status = main([str(arg) for arg in argv])
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err.rstrip("\n")


# --- What is read, and how much ----------------------------------------------------------


def test_a_device_is_not_read(capsys: pytest.CaptureFixture[str]) -> None:
    assert refused(capsys, "world", "check", "/dev/zero") == (
        "/dev/zero: cannot read the layout: not a regular file"
    )


def test_a_pipe_is_not_opened(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    fifo = tmp_path / "fifo.txt"
    os.mkfifo(fifo)  # opening it would wait for a writer forever
    line = refused(capsys, "world", "check", fifo)
    assert line == f"{fifo}: cannot read the layout: not a regular file"
    scenario = tmp_path / "fifo.toml"
    os.mkfifo(scenario)
    line = refused(capsys, "world", "check", scenario)
    assert line == f"{scenario}: cannot read the scenario: not a regular file"


def test_a_huge_map_is_refused_at_its_first_long_row(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    # 10,000 columns, then a sparse 10 GB of nothing: only the first MiB is ever read.
    big = tmp_path / "big.txt"
    with big.open("wb") as handle:
        handle.write(b"A" + b"." * 9999 + b"\n")
        handle.truncate(10**10)
    assert refused(capsys, "world", "check", big) == (
        f"{big}:1:201: this row has more than 200 cells (a layout is at most 200x200 cells)"
    )


def test_a_layout_file_over_a_mebibyte_is_refused(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    padded = tmp_path / "padded.txt"
    padded.write_text(OPEN_5X5 + ("; " + "x" * 1000 + "\n") * 1100)
    assert refused(capsys, "world", "check", padded) == (
        f"{padded}: the layout file is larger than 1048576 bytes"
        " (a layout is at most 200x200 cells)"
    )
    scenario = tmp_path / "padded.toml"
    scenario.write_text('layout = "fig2"\n' + ("# " + "x" * 1000 + "\n") * 1100)
    assert refused(capsys, "world", "check", scenario) == (
        f"{scenario}: the scenario file is larger than 1048576 bytes"
    )


def test_a_utf8_byte_order_mark_is_skipped(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    layout = tmp_path / "bom.txt"
    layout.write_bytes(b"\xef\xbb\xbf" + OPEN_5X5.encode())
    scenario = tmp_path / "bom.toml"
    scenario.write_bytes(b'\xef\xbb\xbflayout = "bom.txt"\n')
    assert main(["world", "check", str(layout), str(scenario)]) == 0
    assert load_layout(layout).shape == (5, 5)


def test_a_symbolic_link_loop_is_named(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    one, other = tmp_path / "one.txt", tmp_path / "other.txt"
    one.symlink_to(other)
    other.symlink_to(one)
    assert (
        refused(capsys, "world", "check", one)
        == f"{one}: cannot read the layout: a symbolic link loop"
    )
    dangling = tmp_path / "dangling.txt"
    dangling.symlink_to(tmp_path / "nothing.txt")
    assert refused(capsys, "world", "check", dangling) == (
        f"{dangling}: no such layout file (shipped layouts: fig2)"
        " (a symbolic link to a missing file)"
    )


def test_a_folder_is_named(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    folder = tmp_path / "maps.txt"
    folder.mkdir()
    assert (
        refused(capsys, "world", "check", folder)
        == f"{folder}: cannot read the layout: a folder, not a regular file"
    )


def test_a_nul_byte_in_a_path_is_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    scenario = tmp_path / "nul.toml"
    scenario.write_text('layout = "a\\u0000b.txt"\n')
    line = refused(capsys, "world", "check", scenario)
    assert line.startswith(f"{scenario}:1:10: layout 'a\\x00b.txt': ")
    assert line.endswith("the layout file's path holds a NUL byte")
    with pytest.raises(InputError, match="holds a NUL byte"):
        load_layout("a\0b.txt")


def test_a_newline_in_a_file_name_stays_on_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    odd = tmp_path / "two\nlines.txt"
    odd.write_text("A.x..\n.....\n.....\n.....\nB...C\n")
    line = refused(capsys, "world", "check", odd)
    assert line.startswith(f"{tmp_path}/two\\nlines.txt:1:3: unknown symbol 'x'")


# --- What the checks name ----------------------------------------------------------------


def test_an_a_walled_in_by_obj_minus_names_a(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    walled = tmp_path / "walled.txt"
    walled.write_text(".-...\n-A-..\n.-...\n.....\nB...C\n")
    assert refused(capsys, "world", "check", walled) == (
        f"{walled}:2:2: terminal A cannot reach B or C without entering Obj- (4-connected moves)"
    )


# --- Every count bounded -----------------------------------------------------------------


def test_world_show_refuses_a_negative_seed(capsys: pytest.CaptureFixture[str]) -> None:
    line = refused(capsys, "world", "show", "--seed", "-1")
    assert line.startswith("attentional world show: Invalid value for '--seed'")


@pytest.mark.parametrize(
    "argv",
    [
        ["world", "rollout", "--moving", "99999999999999999999"],
        ["world", "rollout", "--seed", "-1"],
        ["world", "rollout", "--delay", "inf"],
        ["simulate", "--value-maps", ".", "--out", "x", "--moving", "99999999999999999999"],
    ],
)
def test_huge_or_negative_numbers_on_the_command_line(
    capsys: pytest.CaptureFixture[str], argv: list[str]
) -> None:
    assert "Invalid value for" in refused(capsys, *argv)


def test_the_env_bounds_the_moving_objects() -> None:
    with pytest.raises(InputError, match="99999999999999999999 objects is not 0 to 200"):
        GridWorldEnv(moving=99999999999999999999)
    with pytest.raises(InputError, match="not a bool"):
        GridWorldEnv(moving=True)
    with pytest.raises(InputError, match="is not 0 to 100"):
        GridWorldEnv(route_changes=10**9)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            'layout = "fig2"\n' + '[[moving]]\nkind = "cells"\ncells = [[3, 3]]\n' * 201,
            "s.toml:2:1: moving: List should have at most 200 items after validation, not 201",
        ),
        (
            'layout = "fig2"\n[[moving]]\nkind = "cells"\ncells = [' + "[3, 3], " * 10_001 + "]\n",
            "s.toml:4:9: moving.0.cells: List should have at most 10000 items after validation,"
            " not 10001",
        ),
        (
            'layout = "fig2"\n[[moving]]\nkind = "patrol"\nstart = [3, 3]\nend = [3, 6]\n'
            "phase = 10000000000\n",
            "s.toml:6:9: moving.0.phase: Input should be less than or equal to 1000000000",
        ),
        (
            'layout = "fig2"\n[generate]\ncount = 99999999999999999999\n',
            "s.toml:3:9: generate.count: Input should be less than or equal to 200",
        ),
    ],
)
def test_every_count_in_a_scenario_is_bounded(text: str, expected: str) -> None:
    with pytest.raises(InputError) as caught:
        parse_scenario(text, "s.toml")
    assert str(caught.value) == expected


# --- Finite numbers, strict types --------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('erratic = "yes"', "s.toml:6:11: moving.0.erratic: Input should be a valid boolean"),
        ("phase = 1.0", "s.toml:6:9: moving.0.phase: Input should be a valid integer"),
        ("phase = true", "s.toml:6:9: moving.0.phase: Input should be a valid integer"),
        ('id = "4"', "s.toml:6:6: moving.0.id: Input should be a valid integer"),
    ],
)
def test_scenario_types_are_strict(text: str, expected: str) -> None:
    patrol = 'layout = "fig2"\n[[moving]]\nkind = "patrol"\nstart = [3, 3]\nend = [3, 6]\n'
    with pytest.raises(InputError) as caught:
        parse_scenario(patrol + text + "\n", "s.toml")
    assert str(caught.value) == expected


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("p_pause", "nan", "must be a finite number"),
        ("erratic_fraction", "inf", "must be a finite number"),
        ("corridor_fraction", "-inf", "must be a finite number"),
        ("charge_reward_needs_charge", '"yes"', "Input should be a valid boolean"),
        ("max_steps", "10.0", "Input should be a valid integer"),
        ("max_steps", '"10"', "Input should be a valid integer"),
        ("max_energy", "1000000000", "Input should be less than or equal to 100000"),
        ("max_steps", "9223372036854775808", "Input should be less than or equal to 1000000"),
        ("connectivity", "8.0", "must be the integer 4 or 8, not float 8.0"),
        ("connectivity", "4.0", "must be the integer 4 or 8, not float 4.0"),
        ("connectivity", "true", "must be the integer 4 or 8, not bool True"),
        ("connectivity", '"8"', "must be the integer 4 or 8, not str '8'"),
        ("connectivity", "6", "Input should be 4 or 8"),
    ],
)
def test_world_config_numbers_are_finite_bounded_and_strict(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, field: str, value: str, message: str
) -> None:
    line = refused(
        capsys, "experiment", "fig3", "--set", f"world.{field}={value}", "--out", tmp_path / "o"
    )
    assert line == f"--set world.{field}={value}: world.{field}: {message}"
    config = tmp_path / "c.toml"
    config.write_text(f"[world]\n{field} = {value}\n")
    line = refused(capsys, "experiment", "fig3", "--config", config, "--out", tmp_path / "o")
    assert line.startswith(f"{config}:2:") and line.endswith(f"world.{field}: {message}")


def test_world_config_still_takes_ints_for_floats() -> None:
    assert WorldConfig(p_pause=1, erratic_fraction=0).p_pause == 1.0


def test_connectivity_is_the_integer_4_or_8_in_code_too() -> None:
    assert WorldConfig(connectivity=4).connectivity == 4
    assert type(WorldConfig().connectivity) is int
    for value in (8.0, 4.0, True):
        with pytest.raises(ValueError, match="must be the integer 4 or 8"):
            WorldConfig(connectivity=value)  # type: ignore[arg-type]


# --- Random input to every world reader ---------------------------------------------------

_TOML_VALUES = st.recursive(
    st.none().map(lambda _: 0)
    | st.booleans()
    | st.integers(-(2**70), 2**70)
    | st.floats()
    | st.text(max_size=8),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4)
    ),
    max_leaves=12,
)
_PAIRS = st.lists(st.integers(-3, 60), min_size=2, max_size=2) | st.lists(
    st.lists(st.integers(-3, 60), min_size=2, max_size=2), max_size=4
)
_SCENARIO_KEYS = st.sampled_from(
    [
        "layout",
        "moving",
        "generate",
        "kind",
        "start",
        "end",
        "top_left",
        "bottom_right",
        "cells",
        "phase",
        "erratic",
        "id",
        "changes",
        "at",
        "count",
        "route_changes",
        "clockwise",
    ]
)


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=3000))
def test_random_bytes_are_input_errors_or_layouts(data: bytes) -> None:
    with tempfile.TemporaryDirectory() as folder:
        for name in ("x.txt", "x.toml"):
            path = Path(folder) / name
            path.write_bytes(data)
            try:
                load_layout(path) if name.endswith(".txt") else load_scenario(path)
            except InputError as error:
                assert "\n" not in str(error)


@settings(max_examples=200, deadline=None)
@given(
    st.dictionaries(_SCENARIO_KEYS, _TOML_VALUES, max_size=5),
    st.lists(
        st.tuples(
            st.sampled_from(["patrol", "loop", "cells"]),
            st.dictionaries(_SCENARIO_KEYS, _TOML_VALUES | _PAIRS, max_size=6),
        ),
        max_size=3,
    ),
)
def test_random_toml_scenarios_are_input_errors_or_scenarios(
    top: dict[str, object], moving: list[tuple[str, dict[str, object]]]
) -> None:
    entries = [{"kind": kind, **fields} for kind, fields in moving]
    document = {"layout": "fig2", **top, **({"moving": entries} if entries else {})}
    try:
        text = tomli_w.dumps(document)
    except (TypeError, ValueError):
        return  # not representable in TOML
    try:
        parse_scenario(text, "s.toml")
    except InputError as error:
        assert "\n" not in str(error)
