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
from attentional.trace_file import TRACE, check_trace, read_trace_file
from tests.hostile import cli_verdict, verdict
from tests.npz_edits import Edit, edited, edits, write_edited
from tests.viz.conftest import make_trace

VALID = make_trace()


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
