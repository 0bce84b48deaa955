"""Random bytes and random TOML into every reader of an experiment: one line, exit 2, always.

The readers: the experiment config (``--config``), its ``--set`` values, a
resumed run's simulation records, and ``simulate``'s ``--config`` and ``--set``.
An input that happens to be valid reaches the run, which is replaced here by
one that refuses with a line of its own (``accepted``): valid or not, the
command line answers with one line and exit status 2, and never a traceback.
"""

from __future__ import annotations

import contextlib
import json
import math
import shutil
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from attentional.agent.config import AgentConfig
from attentional.engine.folder import MANIFEST_FILE
from attentional.errors import InputError
from attentional.experiments.registry import EXPERIMENTS, experiment
from attentional.learning.config import TrainingConfig
from attentional.sessions.config import RunConfig
from attentional.world.config import WorldConfig
from tests.agent.conftest import LANE
from tests.experiments.conftest import SMALL
from tests.hostile import ACCEPTED, refused

SETTINGS = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

FIELDS = {
    "experiment": list(RunConfig.model_fields),
    "world": list(WorldConfig.model_fields),
    "training": list(TrainingConfig.model_fields),
    "agent": list(AgentConfig.model_fields),
}
def _accept(*args: object, **kwargs: object) -> None:
    raise InputError("<run>", ACCEPTED)


@pytest.fixture
def no_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    """Valid input reaches a run that refuses: nothing is computed, nothing written."""
    for name in ("fig3", "forward-models", "ablations"):
        monkeypatch.setitem(EXPERIMENTS, name, replace(experiment(name), run=_accept))


# --- strategies ----------------------------------------------------------------------------

_SCALARS = st.one_of(
    st.integers(-(2**70), 2**70),
    st.sampled_from([0, 1, -1, 2, 3, 4, 8, 10_000, 10_001, 2**32, 2**63, -(2**63)]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, 0.5, 1.0, -0.0, 1e308, 5e-324]),
    st.booleans(),
    st.text(max_size=40),
    st.sampled_from(["fig2", "generated:3", "a\x00b", "a\nb", "", "x" * 5000, "../../etc"]),
    st.dates(),
    st.datetimes(),
)
VALUES = st.recursive(
    _SCALARS,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=3)
    ),
    max_leaves=8,
)


@st.composite
def documents(draw: st.DrawFn) -> dict[str, Any]:
    """A TOML document over the config's sections: real keys mostly, random values."""
    document: dict[str, Any] = {}
    for _ in range(draw(st.integers(1, 4))):
        section = draw(st.sampled_from([*FIELDS, "wrld", "experiment"]) | st.text(max_size=6))
        keys = FIELDS.get(section, ["x"])
        table = document.setdefault(section, {})
        if not isinstance(table, dict):
            continue
        for _ in range(draw(st.integers(1, 4))):
            key = draw(st.sampled_from(keys) | st.text(max_size=8))
            table[key] = draw(VALUES)
    return document


@st.composite
def set_values(draw: st.DrawFn) -> str:
    """``section.key=value``: a real field mostly, its value any text or a TOML value."""
    section = draw(st.sampled_from(list(FIELDS)) | st.text(max_size=6))
    key = draw(st.sampled_from(FIELDS.get(section, ["x"])) | st.text(max_size=8))
    value = draw(st.text(max_size=60) | st.sampled_from(["[" * 3000, "{a=" * 3000, "nan", "inf"]))
    if draw(st.booleans()):
        drawn = draw(VALUES)
        with contextlib.suppress(TypeError, ValueError):  # not representable in TOML
            value = tomli_w.dumps({"v": drawn})[4:].rstrip("\n")
    return draw(st.sampled_from([f"{section}.{key}={value}", f"{section}.{key}", value]))


def _toml(document: dict[str, Any]) -> bytes | None:
    try:
        return tomli_w.dumps(document).encode("utf-8")
    except (TypeError, ValueError):
        return None  # not representable in TOML (a NUL in a key, say)


# --- the experiment config -----------------------------------------------------------------


@SETTINGS
@given(content=st.binary(max_size=300) | st.text(max_size=300).map(str.encode))
def test_random_bytes_as_the_config(
    content: bytes, tmp_path: Path, no_runs: None, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "config.toml"
    config.write_bytes(content)
    refused(["experiment", "fig3", "--out", str(tmp_path / "out"), "--config", str(config)], capsys)
    assert not (tmp_path / "out").exists()


@SETTINGS
@given(document=documents())
def test_random_toml_as_the_config(
    document: dict[str, Any], tmp_path: Path, no_runs: None, capsys: pytest.CaptureFixture[str]
) -> None:
    content = _toml(document)
    if content is None:
        return
    config = tmp_path / "config.toml"
    config.write_bytes(content)
    for command in ("fig3", "forward-models", "ablations"):
        argv = ["experiment", command, "--out", str(tmp_path / "out"), "--config", str(config)]
        refused(argv, capsys)
    assert not (tmp_path / "out").exists()


@SETTINGS
@given(overrides=st.lists(set_values(), min_size=1, max_size=3))
def test_random_set_values(
    overrides: list[str], tmp_path: Path, no_runs: None, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["experiment", "fig3", "--out", str(tmp_path / "out")]
    for override in overrides:
        argv += ["--set", override]
    refused(argv, capsys)
    assert not (tmp_path / "out").exists()


# --- records -------------------------------------------------------------------------------


@st.composite
def records(draw: st.DrawFn) -> bytes:
    """Random bytes, random JSON, or a real-looking record with random parts."""
    kind = draw(st.sampled_from(["bytes", "json", "edited"]))
    if kind == "bytes":
        return draw(st.binary(max_size=200))
    if kind == "json":
        return json.dumps(draw(VALUES), default=str).encode("utf-8")
    record: dict[str, Any] = {"fingerprint": draw(st.text(max_size=64)), "simulation": 1}
    record["point"] = draw(st.sampled_from([0, "0", None, True]))
    record["seed"] = draw(st.sampled_from([1, "1", None, True]))
    record["session"] = draw(VALUES)
    return json.dumps(record, default=str).encode("utf-8")


@SETTINGS
@given(content=records())
def test_random_records(
    content: bytes, fig3_one_worker: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "run"
    if folder.exists():
        shutil.rmtree(folder)
    (folder / "simulations").mkdir(parents=True)
    shutil.copy(fig3_one_worker / MANIFEST_FILE, folder / MANIFEST_FILE)
    for record in sorted((fig3_one_worker / "simulations").iterdir()):
        shutil.copy(record, folder / "simulations" / record.name)
    (folder / "simulations" / "sim-00000-00001.json").write_bytes(content)
    err = refused(["experiment", "fig3", "--out", str(folder), *SMALL, "--workers", "1"], capsys)
    assert err.startswith(str(folder / "simulations" / "sim-00000-00001.json")), err


# --- simulate ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def lane_maps(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    from attentional.cli import main

    folder = tmp_path_factory.mktemp("lane")
    layout_file = folder / "lane.txt"
    layout_file.write_text(LANE, encoding="utf-8")
    value_maps = folder / "value_maps"
    assert main(["train", "--exact", "--layout", str(layout_file), "--out", str(value_maps)]) == 0
    return layout_file, value_maps


@SETTINGS
@given(document=documents(), overrides=st.lists(set_values(), max_size=2))
def test_random_input_to_simulate(
    document: dict[str, Any],
    overrides: list[str],
    lane_maps: tuple[Path, Path],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import gymnasium

    # The world of a valid config is not built: its numbers are the world's own to bound.
    monkeypatch.setattr(gymnasium, "make", _accept)
    content = _toml(document)
    if content is None:
        return
    config = tmp_path / "config.toml"
    config.write_bytes(content)
    layout_file, value_maps = lane_maps
    out = tmp_path / "out"
    argv = ["simulate", "--value-maps", str(value_maps), "--layout", str(layout_file)]
    argv += ["--out", str(out), "--config", str(config)]
    for override in overrides:
        argv += ["--set", override]
    refused(argv, capsys)
