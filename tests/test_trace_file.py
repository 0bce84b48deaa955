"""The trace file's declaration (trace_file.TRACE): one edit of a valid trace, taken or refused.

A hostile user edits one array of a ``trace.npz`` (another dtype, another
shape, a value out of range, a missing or an extra array, a header claiming a
huge array); ``replay --html`` either writes the page of a trace that still
means a session, or refuses the file in one line with status 2, never a
traceback.
"""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from attentional.cli import main
from attentional.errors import InputError
from attentional.trace_file import NEED_FIELDS, TRACE, check_trace, read_trace_file
from tests.hostile import cli_verdict, verdict
from tests.npz_edits import Edit, edited, edits, write_edited
from tests.viz.conftest import STEPS, make_need_trace, make_trace

VALID = make_trace()
NEEDY = make_need_trace()
"""The hand-made trace in a world with water (capacity 50) and food (80) beside energy."""


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(edit=edits(list(VALID)), compressed=st.booleans())
def test_an_edited_trace_is_replayed_or_refused_in_one_line(
    edit: Edit, compressed: bool, capsys: pytest.CaptureFixture[str]
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path, page = Path(folder) / "trace.npz", Path(folder) / "replay.html"
        write_edited(path, edited(VALID, edit), compressed)
        status = cli_verdict("trace.npz", ["replay", str(path), "--html", str(page)], capsys)
        assert page.exists() == (status == 0), edit
        if status == 0:  # what was taken still means a session: it is checked as written
            check_trace(read_trace_file(path), path)


@settings(max_examples=40, deadline=None)
@given(edit=edits(list(VALID)))
def test_an_edited_trace_read_back_keeps_its_meaning_or_is_refused(edit: Edit) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "trace.npz"
        arrays = edited(VALID, edit)
        write_edited(path, arrays, compressed=True)
        loaded = verdict("trace.npz", lambda: read_trace_file(path))
        if loaded is None:
            return
        assert set(loaded) == {name for name in arrays}
        for name, array in loaded.items():  # the same numbers, whatever integer type held them
            if array.dtype.kind != "U":
                np.testing.assert_array_equal(array, np.asarray(arrays[name]), err_msg=str(edit))


@settings(max_examples=40, deadline=None)
@given(edit=edits(list(NEEDY)))
def test_an_edited_trace_with_needs_keeps_its_meaning_or_is_refused(edit: Edit) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "trace.npz"
        write_edited(path, edited(NEEDY, edit), compressed=True)
        loaded = verdict("trace.npz", lambda: read_trace_file(path))
        if loaded is None or "need_levels" not in loaded:
            return
        capacities = loaded["need_capacities"]
        assert np.all((loaded["need_levels"] >= 0) & (loaded["need_levels"] <= capacities))
        assert int(loaded["energy"].max()) <= int(loaded["max_energy"])


def test_the_valid_trace_is_read_as_written(tmp_path: Path) -> None:
    path = tmp_path / "trace.npz"
    np.savez_compressed(path, **VALID)
    loaded = read_trace_file(path)
    assert sorted(loaded) == sorted(VALID)
    assert all(loaded[key].dtype == VALID[key].dtype for key in VALID)


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("position", np.array([[1.0, 1.0]] * 30), "position is of dtype float64, not int"),
        ("layout_cells", np.full((10, 8), 99, np.int8), "layout_cells holds 99, outside 0 .. "),
        (
            "layout_cells",
            np.zeros((5000, 5000), np.int8),
            "layout_cells has 5000 rows, more than 200",
        ),
        ("energy", np.full(30, 2**40), "energy holds 1099511627776, outside 0 .. 100000"),
        ("goal_ids", np.array([1, 2]), "goal_ids is of dtype int64, not str"),
    ],
    ids=["float-positions", "cell-code", "5000-rows", "beyond-32-bits", "ints-for-names"],
)
def test_what_the_replay_tripped_on_is_one_line(
    name: str, value: np.ndarray, message: str, tmp_path: Path
) -> None:
    path = tmp_path / "trace.npz"
    np.savez_compressed(path, **{**VALID, name: value})
    with pytest.raises(InputError, match="not a readable trace: " + re.escape(message)):
        read_trace_file(path)


def test_the_largest_session_is_the_cap_and_memory_binds_first() -> None:
    # 10^6 steps, 1000 goals, 200 objects, 200 x 200 cells: the detailed trace's arrays.
    assert TRACE.max_bytes > 32 * 10**9
    assert TRACE.dims["rows"] == TRACE.dims["cols"] == 200


def test_a_trace_of_a_huge_claimed_goal_table_is_refused_before_reading(tmp_path: Path) -> None:
    # (10^6 steps x 1000 goals) x 8 bytes x 4 arrays: within every dimension's bound, 32 GB
    # in all; refused from the headers before anything is allocated (no MemoryError).
    path = tmp_path / "trace.npz"
    arrays = {**VALID, "energy": ("huge", (10**6,), "<i8")}
    write_edited(path, arrays, compressed=True)
    with pytest.raises(InputError, match=r"energy\.npy claims shape"):
        read_trace_file(path)
    assert main(["replay", str(path), "--html", str(tmp_path / "r.html")]) == 2


def test_a_trace_with_needs_is_read_as_written(tmp_path: Path) -> None:
    path = tmp_path / "trace.npz"
    np.savez_compressed(path, **NEEDY)
    loaded = read_trace_file(path)
    assert sorted(loaded) == sorted(NEEDY)
    np.testing.assert_array_equal(loaded["need_levels"], NEEDY["need_levels"])
    assert loaded["need_names"].tolist() == ["water", "food"]
    assert loaded["need_stations"].tolist() == ["W", "F"]


def _levels_with(step: int, need: int, value: int) -> np.ndarray:
    levels = NEEDY["need_levels"].copy()
    levels[step, need] = value
    return levels


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            {"need_levels": NEEDY["need_levels"].astype(np.float64)},
            "need_levels is of dtype float64, not int",
        ),
        (
            {"need_levels": np.zeros((STEPS, 3), np.int64)},
            "need_levels has shape (30, 3), expected (steps, needs) with needs = 2",
        ),
        ({"need_levels": _levels_with(7, 1, 81)}, "need_levels[7, 1] holds 81, above food's "),
        ({"need_levels": _levels_with(3, 0, -1)}, "need_levels holds -1, outside 0 .. 100000"),
        ({"need_capacities": np.array([50, 0])}, "need_capacities holds 0, outside 1 .. 100000"),
        ({"need_names": np.array(["water", "Food"])}, "need_names[1] is 'Food', not the name"),
        ({"need_names": np.array(["water", "water"])}, "need_names[1] is 'water', not the name"),
        ({"need_names": np.array(["water", "energy"])}, "need_names[1] is 'energy', not the"),
        ({"need_stations": np.array(["W", "W"])}, "need_stations[1] is 'W', not one of W, F, H"),
        ({"need_stations": np.array(["W", "C"])}, "need_stations[1] is 'C', not one of W, F, H"),
        ({"max_energy": np.array(400)}, "energy[0] holds 600, above max_energy 400"),
        ({"need_capacities": None}, "missing need_capacities"),
        (
            {
                "need_levels": np.zeros((STEPS, 4), np.int64),
                "need_names": np.array(list("abcd")),
                "need_stations": np.array(list("WFHW")),
                "need_capacities": np.ones(4, np.int64),
            },
            "need_names has 4 needs, more than 3",
        ),
    ],
    ids=[
        "float-levels",
        "three-columns",
        "above-capacity",
        "negative",
        "zero-capacity",
        "upper-case-name",
        "twice-a-name",
        "named-energy",
        "twice-a-station",
        "station-c",
        "energy-above-its-capacity",
        "capacities-missing",
        "four-needs",
    ],
)
def test_a_hostile_trace_with_needs_is_refused_in_one_line(
    edit: dict[str, np.ndarray | None],
    message: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    path = tmp_path / "trace.npz"
    arrays = {**NEEDY, **edit}
    np.savez_compressed(path, **{name: a for name, a in arrays.items() if a is not None})
    with pytest.raises(InputError, match="not a readable trace: " + re.escape(message)):
        read_trace_file(path)
    assert main(["replay", str(path), "--html", str(tmp_path / "replay.html")]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and message in err
    assert not (tmp_path / "replay.html").exists()


def test_a_one_need_trace_has_no_need_arrays_and_every_one_of_them_comes_together() -> None:
    assert not set(NEED_FIELDS) & set(VALID)
    assert {TRACE.arrays[name].group for name in NEED_FIELDS} == {"needs"}
