"""The manifest of a folder the project writes: ``.attentional.json``, naming its one kind.

Every folder a command writes holds one kind of thing: a set of value maps
(``train``), one session (``simulate``), one experiment's results (``fig3``,
``compare``, ...) or one sweep's. Its manifest says which, and a command
refuses, in one line, a folder of another kind. A results folder's manifest
also lists the files runs wrote there (:mod:`attentional.engine.folder`); a
value-map folder's says what its maps were trained with, the same for all of
them (:class:`ValueMapsOrigin`): one layout, one seed, one set of training
settings, so that maps of two seeds are never mixed in one folder.

**Folders written before manifests.** A folder without one is taken for what
its files show: value-map pairs or ``quality.json`` make it a folder of value
maps (its origin read from the sidecars, refused if they disagree); a
``provenance.json``, a ``summary.json`` or a ``simulations/`` folder make it a
results folder, whose own kind a results run learns from its files as before.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from attentional.errors import InputError
from attentional.inputs import read_json, validation_error
from attentional.io import write_json_atomic

MANIFEST_FILE = ".attentional.json"
"""The manifest's name inside a folder the project writes."""

FORMAT = 1
MAX_MANIFEST_BYTES = 16 << 20
"""The largest manifest read (a run's lists about 1 KB)."""

VALUE_MAPS = "value-maps"
"""The kind of a folder of value maps (``attentional train --out``)."""

RESULTS_FILES = ("provenance.json", "summary.json", "simulations")
"""What only a results folder holds (a folder without a manifest is known by them)."""

_VALUE_MAP_FILE = re.compile(r"^.+-([1-9][0-9]*|exact)\.npz$")


class ValueMapsOrigin(BaseModel):
    """What every value map of a folder was made with (a learned map's seed; exact ones none).

    Attributes:
        layout: The layout's name.
        layout_hash: Its content hash.
        seed: The training seed of its learned maps (None while it holds exact maps only).
        training: The training settings but the iterations and snapshots (which give levels).
    """

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)

    layout: str = Field(max_length=4096)
    layout_hash: str = Field(max_length=128)
    seed: int | None = Field(None, ge=0)
    training: dict[str, Any]


class FolderManifest(BaseModel):
    """``.attentional.json``: written and read back through this model."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)

    format: int = Field(FORMAT, ge=FORMAT, le=FORMAT)
    kind: str = Field(max_length=100)
    files: dict[str, str] = Field(default_factory=dict)
    """Each output file a run wrote, with the SHA-256 of what it wrote."""
    pending: list[str] = Field(default_factory=list)
    """The names being written right now (a run killed mid-write leaves them)."""
    records: bool = False
    """Whether ``simulations/`` holds records."""
    settings: dict[str, Any] | None = None
    """The settings of those records."""
    value_maps: ValueMapsOrigin | None = None
    """What a folder of value maps' maps were made with."""


def read_manifest(folder: str | Path, advice: str = "use another --out") -> FolderManifest | None:
    """A folder's manifest (None if it has none).

    Raises:
        InputError: If it is there but not a manifest (one line naming it and why).
    """
    path = Path(folder) / MANIFEST_FILE
    if not (path.exists() or path.is_symlink()):
        return None
    try:
        data = read_json(path, "folder manifest", MAX_MANIFEST_BYTES)
    except FileNotFoundError:
        raise InputError(path, f"not a folder manifest (a broken link); {advice}") from None
    except InputError as error:
        why = error.message.replace("the folder manifest ", "").removeprefix("is ")
        raise InputError(path, f"not a folder manifest ({why}); {advice}") from None
    try:
        return FolderManifest.model_validate(data)
    except ValidationError as error:
        fault = validation_error(error, path)
        raise InputError(path, f"not a folder manifest ({fault.message}); {advice}") from None


def write_manifest(folder: str | Path, manifest: FolderManifest) -> None:
    """Write a folder's manifest atomically (a results folder's without ``value_maps``)."""
    document = manifest.model_dump(mode="json")
    if document["value_maps"] is None:  # the bytes results folders have always had
        del document["value_maps"]
    write_json_atomic(Path(folder) / MANIFEST_FILE, document)


def inferred_kind(folder: str | Path) -> str | None:
    """What a folder without a manifest holds, from its files: value maps, results or nothing.

    Returns:
        :data:`VALUE_MAPS`, ``"results"`` or None (an empty folder, or other files only).
    """
    path = Path(folder)
    if not path.is_dir():
        return None
    try:
        names = [entry.name for entry in path.iterdir()]
    except OSError as error:
        raise InputError(path, f"cannot read it: {error.strerror or error}") from None
    if any(name in RESULTS_FILES for name in names):
        return "results"
    is_map = any(_VALUE_MAP_FILE.match(name) for name in names) or "quality.json" in names
    return VALUE_MAPS if is_map else None


def kind_words(kind: str) -> str:
    """A kind as messages name it: ``value maps (attentional train)``, ``the results of ...``."""
    if kind == VALUE_MAPS:
        return "value maps (attentional train)"
    if kind == "results":
        return "the results of a run"
    command = kind if kind in ("simulate", "sweep") else f"experiment {kind}"
    return f"the results of `attentional {command}`"
