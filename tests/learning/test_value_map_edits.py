"""A value map and a joint table edited by hand: loaded with the same meaning, or one line.

One edit of the ``.npz`` (``q``'s dtype, shape or a value; an array removed or
added; a header claiming a huge table) or of its sidecar (a field removed,
added, of another type or out of range: gamma = 5, iterations = 5 in an exact
map's sidecar, a layout source of ``../../etc/passwd``): :func:`load_value_map`
gives the same table, or one :class:`~attentional.errors.InputError`.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from attentional.errors import InputError
from attentional.learning.config import TrainingConfig
from attentional.learning.files import load_value_map, save_value_map
from attentional.learning.joint_files import load_joint_table, save_joint_tables
from attentional.learning.subproblems import build_subproblem
from attentional.learning.training import exact_value_map, make_value_map
from attentional.world.config import WorldConfig
from tests.hostile import verdict
from tests.learning.conftest import TINY_5X5, layout_of
from tests.npz_edits import Edit, edited, edits, write_edited

TINY = layout_of(TINY_5X5, "tiny")
_FOLDER = Path(tempfile.mkdtemp(prefix="value-maps-"))
_PROBLEM = build_subproblem("goto_B", TINY, TrainingConfig())
_Q = np.arange(25 * 9, dtype=np.float64).reshape(25, 9) / 7
LEARNED = save_value_map(
    make_value_map(_PROBLEM, _Q, TINY, TrainingConfig(), 250_000, 3, "q_learning"), _FOLDER
)
EXACT = save_value_map(exact_value_map(_PROBLEM, TINY, TrainingConfig()), _FOLDER)
JOINT = _FOLDER / "joint-exact.npz"
save_joint_tables(_FOLDER, TINY, TrainingConfig(), WorldConfig(), 0, exact=True)

VALUES: tuple[Any, ...] = (
    None,
    -1,
    0,
    5,
    0.5,
    1.0,
    5.0,
    2**70,
    "5",
    True,
    [],
    {},
    "../../etc/passwd",
)


def _copy(source: Path, folder: Path) -> Path:
    for suffix in (".npz", ".json"):
        shutil.copy(source.with_suffix(suffix), folder / source.with_suffix(suffix).name)
    return folder / source.name


@settings(max_examples=50, deadline=None)
@given(source=st.sampled_from([LEARNED, EXACT, JOINT]), edit=edits(["q"]), compressed=st.booleans())
def test_an_edited_table_is_the_same_table_or_one_line(
    source: Path, edit: Edit, compressed: bool
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = _copy(source, Path(folder))
        with np.load(source, allow_pickle=False) as data:
            q = data["q"]
        write_edited(path, edited({"q": q}, edit), compressed)
        loaded = verdict("value map .npz", lambda: load_value_map(path, TINY))
        if loaded is not None:  # only a file whose q is the sidecar's checksum is taken
            np.testing.assert_array_equal(loaded.q, q)


@settings(max_examples=60, deadline=None)
@given(
    source=st.sampled_from([LEARNED, EXACT, JOINT]),
    key=st.sampled_from(
        [
            "alpha",
            "gamma",
            "epsilon",
            "iterations",
            "seed",
            "method",
            "num_states",
            "layout",
            "layout_source",
            "layout_hash",
            "q_sha256",
            "training",
            "format",
            "goal",
            "extra",
        ]
    ),
    change=st.sampled_from(["drop", "set"]),
    value=st.sampled_from(VALUES),
)
def test_an_edited_sidecar_is_the_same_map_or_one_line(
    source: Path, key: str, change: str, value: Any
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = _copy(source, Path(folder))
        sidecar = json.loads(path.with_suffix(".json").read_text("utf-8"))
        if change == "drop":
            sidecar.pop(key, None)
        else:
            sidecar[key] = value
        path.with_suffix(".json").write_text(json.dumps(sidecar), "utf-8")
        if source == JOINT:
            loaded: Any = verdict("joint table", lambda: load_joint_table(folder, TINY, "exact"))
        else:
            loaded = verdict("value-map sidecar", lambda: load_value_map(path, TINY))
        if loaded is None:
            return
        q = loaded if source == JOINT else loaded.q
        with np.load(source, allow_pickle=False) as data:
            np.testing.assert_array_equal(q, data["q"])
        meaningful = {"alpha", "gamma", "epsilon", "iterations", "seed", "method", "goal"}
        if key in meaningful and source != JOINT:  # what it says is what the file says
            assert getattr(loaded, key) == sidecar.get(key), (key, value)


@pytest.mark.parametrize(
    ("source", "key", "value", "message"),
    [
        (EXACT, "iterations", 5, "an exact map (value_iteration) has no iterations"),
        (LEARNED, "gamma", 5.0, "gamma: Input should be less than 1"),
        (LEARNED, "iterations", 7, "the sidecar says level 7, its file name 250000"),
    ],
    ids=["iterations-on-exact", "gamma-5", "level-not-the-name"],
)
def test_what_a_sidecar_said_silently_is_one_line(
    source: Path, key: str, value: Any, message: str, tmp_path: Path
) -> None:
    path = _copy(source, tmp_path)
    sidecar = json.loads(path.with_suffix(".json").read_text("utf-8"))
    sidecar[key] = value
    path.with_suffix(".json").write_text(json.dumps(sidecar), "utf-8")
    with pytest.raises(InputError) as caught:
        load_value_map(path)
    assert message in str(caught.value)


def test_values_near_the_float_limit_are_refused_before_numpy_overflows(tmp_path: Path) -> None:
    q = np.full((25, 9), 1.7e308)
    problem = build_subproblem("goto_B", TINY, TrainingConfig())
    saved = save_value_map(
        make_value_map(problem, q, TINY, TrainingConfig(), 1000, 0, "q_learning"), tmp_path
    )
    with pytest.raises(InputError, match=r"'q' holds values beyond \+-1e\+15"):
        load_value_map(saved)


def test_a_sidecar_naming_another_file_as_its_layout_does_not_make_show_read_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.hostile import refused

    path = _copy(LEARNED, tmp_path)
    sidecar = json.loads(path.with_suffix(".json").read_text("utf-8"))
    sidecar["layout_source"] = "../../etc/passwd"
    path.with_suffix(".json").write_text(json.dumps(sidecar), "utf-8")
    err = refused(["value-maps", "show", str(path)], capsys, "value-map sidecar")
    assert err == (
        f"{path}: its sidecar names '../../etc/passwd', not a layout file; pass --layout NAME|PATH"
    )
