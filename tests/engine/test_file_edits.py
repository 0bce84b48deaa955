"""The engine's own files edited by hand: a simulation record, provenance.json, the folder
manifest. One edit anywhere in a valid file: used as it is, or refused in one line."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings

from attentional.engine.folder import ResultsFolder
from attentional.engine.provenance import Invocation, Provenance, write_provenance
from attentional.engine.record import (
    RecordError,
    SessionRow,
    check_session_record,
    read_record_file,
)
from attentional.errors import InputError
from attentional.manifest import FolderManifest, write_manifest
from attentional.sessions.config import ExperimentConfig
from tests.hostile import cli_verdict, refused, verdict
from tests.json_edits import edited, edits

SESSION: dict[str, Any] = {
    **{name: 0 for name in SessionRow.model_fields},
    "outcome": "success",
    "deliveries": 10,
    "depleted": False,
    "depleted_need": "",
    "homeostatic_deviation": 0.0425,
    "switch_success": True,
    "steps": 812,
    "min_energy": 312,
    "mean_recharge_cycle_length": 41.5,
    "prediction_error_sum": 3.25,
}
RECORD: dict[str, Any] = {
    "fingerprint": "f" * 64,
    "point": 0,
    "simulation": 1,
    "seed": 1,
    "value_maps": {"set": "s0", "sha256": "a" * 64},
    "session": SESSION,
}
IDENTITY = {"point": 0, "simulation": 1, "seed": 1}


def _use(path: Path) -> dict[str, Any]:
    """A record read and checked as a resumed run does (its fault one line naming the file)."""
    record = read_record_file(path)
    try:
        check_session_record(record, IDENTITY)
    except RecordError as error:
        raise InputError(path, f"not a record this run can use ({error})") from None
    return record


def test_the_hand_made_record_is_a_valid_one(tmp_path: Path) -> None:
    path = tmp_path / "sim-00000-00001.json"
    path.write_text(json.dumps(RECORD), "utf-8")
    assert _use(path) == RECORD


@settings(max_examples=60, deadline=None)
@given(edit=edits(RECORD))
def test_an_edited_record_is_used_as_it_is_or_refused_in_one_line(edit: Any) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "sim-00000-00001.json"
        document = edited(RECORD, edit)
        path.write_text(json.dumps(document), "utf-8")
        used = verdict("simulation record", lambda: _use(path))
        if used is not None:
            assert used == document  # nothing converted: what the file says
            row = SessionRow.model_validate(used["session"])
            assert all(
                -(2**63) <= value < 2**63
                for value in row.model_dump().values()
                if type(value) is int
            )


def test_an_integer_beyond_64_bits_is_refused_when_the_record_is_read(tmp_path: Path) -> None:
    path = tmp_path / "sim-00000-00001.json"
    path.write_text(json.dumps({**RECORD, "session": {**SESSION, "steps": 2**64}}), "utf-8")
    with pytest.raises(InputError, match="the integer 18446744073709551616 does not fit in 64"):
        read_record_file(path)


def _results_folder(folder: Path, provenance: dict[str, Any] | None = None) -> None:
    """A sweep's folder as a run leaves it: its manifest and its provenance.json."""
    write_manifest(folder, FolderManifest(kind="sweep", files={"provenance.json": "0" * 64}))
    if provenance is None:
        write_provenance(folder, PROVENANCE_OF)
    else:
        (folder / "provenance.json").write_text(json.dumps(provenance), "utf-8")


PROVENANCE_OF = Provenance(
    "sweep",
    ExperimentConfig().model_dump(mode="json", exclude_none=True),
    Invocation(("attentional", "sweep", "grid.toml", "--out", "runs/x"), ("agent.decay=0.5",)),
    {"fig2": "b" * 64},
    {"shipped": "c" * 64},
    {"seed0": "d" * 64},
    {"sweep": {"agent.decay": [0.1, 0.9]}},
)
PROVENANCE = PROVENANCE_OF.as_json()


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(edit=edits(PROVENANCE))
def test_show_of_an_edited_provenance_prints_or_refuses_in_one_line(
    edit: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        _results_folder(Path(folder), edited(PROVENANCE, edit))
        cli_verdict("provenance.json", ["show", folder], capsys)


def test_show_of_a_provenance_whose_config_is_a_string_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # It ended in an AttributeError.
    _results_folder(tmp_path, {**PROVENANCE, "config": "fig2"})
    err = refused(["show", str(tmp_path)], capsys, "provenance.json")
    assert err == f"{tmp_path / 'provenance.json'}: config: Input should be a valid dictionary"


MANIFEST = FolderManifest(
    kind="sweep",
    files={"provenance.json": "0" * 64, "summary.json": "1" * 64},
    pending=["table.csv"],
    records=True,
    settings={"sweep": {"agent.decay": [0.1]}},
).model_dump(mode="json")


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(edit=edits(MANIFEST))
def test_an_edited_manifest_is_held_or_refused_in_one_line(
    edit: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        write_provenance(folder, PROVENANCE_OF)
        (folder / ".attentional.json").write_text(json.dumps(edited(MANIFEST, edit)), "utf-8")

        def hold() -> bool:
            with ResultsFolder(folder, "sweep", ("summary.json",)):
                return True

        verdict("folder manifest", hold)
        cli_verdict("folder manifest", ["show", name], capsys)


def test_a_backend_that_cannot_start_leaves_no_provenance_and_no_claim(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    # A failed Ray start left a provenance.json behind: the backend now starts first.
    from attentional.engine import jobs
    from tests.engine.conftest import write_sweep

    def cannot_start(*args: Any) -> Any:
        raise InputError("--backend ray", "cannot start or reach Ray: no head")

    monkeypatch.setattr(jobs, "open_backend", cannot_start)
    out = tmp_path / "out"
    err = refused(["sweep", str(write_sweep(tmp_path)), "--out", str(out)], capsys, "folders")
    assert err == "--backend ray: cannot start or reach Ray: no head"
    assert sorted(p.name for p in out.iterdir()) == [".attentional.lock"]
