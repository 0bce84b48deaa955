"""A results folder (SPEC 4.4): held by one run at a time, holding only what runs wrote.

**The lock.** A run takes an exclusive lock on ``OUT/.attentional.lock`` for as long
as it reads and writes the folder (:class:`attentional.engine.lock.FolderLock`, which
``train`` holds on its folder too): a second run into the same folder is refused
with one line naming the folder and the other run's process; the lock of a killed
run is taken over.

**The manifest.** ``OUT/.attentional.json`` lists what runs of this project
wrote there: the kind of run, each output file with the SHA-256 of what was
written, the names being written right now (a run killed mid-write leaves them
listed, so the next run knows them for its own), whether ``simulations/`` holds
records, and the settings of those records. A run refuses a folder in which a
file it would write exists but was not written by a run (a hand-written
``config.toml``, a file edited since), before it writes anything; files under
other names are left alone.

**Leftovers.** The temporary files that a run killed mid-write leaves behind
(``.collisions.png.XXXXXXXX.png``, ``simulations/.sim-00003.json.XXXXXXXX.tmp``)
are removed by the next run that holds the folder.
"""

from __future__ import annotations

import contextlib
import hashlib
import re
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, Protocol

from attentional.engine.lock import LOCK_FILE, FolderInUse, FolderLock
from attentional.errors import InputError
from attentional.io import is_temporary_of, write_json_atomic, write_text_atomic
from attentional.manifest import (
    MANIFEST_FILE,
    VALUE_MAPS,
    FolderManifest,
    inferred_kind,
    kind_words,
    read_manifest,
    write_manifest,
)
from attentional.summaries.files import SummaryModel, write_summary

__all__ = [
    "LOCK_FILE",
    "MANIFEST_FILE",
    "RECORDS",
    "FolderInUse",
    "ResultsFolder",
    "final_writes",
]


RECORDS = "simulations"
"""The folder of simulation records inside a results folder."""


_RECORD_TEMPORARY = re.compile(r"\.(?P<record>sim-\d+(-\d+)?\.json)\..+")


class Display(Protocol):
    """A run's progress display, held by its folder (:class:`~.progress.RunProgress`)."""

    def files(self) -> contextlib.AbstractContextManager[None]:
        """Around the files written after the sessions."""
        ...

    def close(self) -> None:
        """Stop drawing."""
        ...


class ResultsFolder:
    """A results folder, locked for this run while the ``with`` block lasts.

    ``with ResultsFolder(out, kind, outputs) as folder:`` makes the folder (and
    its parents), takes the lock, writes this process's id into the lock file,
    reads the manifest and checks that every one of ``outputs`` that exists was
    written by a run of ``kind``.

    Args:
        path: The folder.
        kind: The run (``"fig3"``, ``"simulate"``, ...): a folder holds one kind.
        outputs: The names of the files this run may write (``simulations``: the
            records folder).

    Raises:
        InputError: If the folder cannot be made or locked (a file in the way, no
            permission), or holds a file this run would write that no run wrote.
        FolderInUse: If another live process holds it.
    """

    def __init__(self, path: Path, kind: str = "", outputs: Iterable[str] = ()) -> None:
        self.path = Path(path)
        self.kind = kind
        self.outputs = tuple(outputs)
        self._lock = FolderLock(self.path)
        self._manifest: dict[str, Any] = _empty_manifest(kind)
        self.display: Display | None = None  # the run's progress, closed with the folder

    def __enter__(self) -> ResultsFolder:
        self._lock.acquire()
        try:
            self._manifest = self._read_manifest()
            self._check_outputs()
            self._remove_leftovers()
        except BaseException:
            self._lock.release()
            raise
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        try:
            if self.display is not None:
                self.display.close()
                self.display = None
        finally:
            self._lock.release()

    @property
    def settings(self) -> dict[str, Any] | None:
        """The settings the records in ``simulations/`` were made with (None if unknown)."""
        settings = self._manifest.get("settings")
        return settings if isinstance(settings, dict) else None

    def claim_records(self, settings: dict[str, Any]) -> None:
        """Note that ``simulations/`` holds (or is about to hold) records made with ``settings``."""
        self._manifest.update(records=True, settings=settings)
        self._save()

    @contextlib.contextmanager
    def writing(self, names: Iterable[str]) -> Iterator[None]:
        """Around the writes of output files: listed as being written, then with their hashes.

        A run killed inside the block leaves the names listed as being written,
        so the next run takes the files there, whole or not, for its own.
        """
        names = list(names)
        pending = self._manifest["pending"]
        pending.extend(name for name in names if name not in pending)
        self._save()
        yield
        for name in names:
            target = self.path / name
            if target.is_file():
                self._manifest["files"][name] = _sha256(target)
            else:
                self._manifest["files"].pop(name, None)
            pending.remove(name)
        self._save()

    def _save(self) -> None:
        write_manifest(self.path, FolderManifest.model_validate(self._manifest))

    def _read_manifest(self) -> dict[str, Any]:
        manifest = read_manifest(self.path)
        if manifest is None:
            if inferred_kind(self.path) == VALUE_MAPS:
                raise InputError(
                    self.path, f"holds {kind_words(VALUE_MAPS)}, not results; use another --out"
                )
            return _empty_manifest(self.kind)
        data = manifest.model_dump(mode="json")
        is_used = data["files"] or data["pending"] or data["records"]
        if data["kind"] != self.kind and (is_used or data["kind"] == VALUE_MAPS):
            raise InputError(self.path, f"holds {kind_words(data['kind'])}; use another --out")
        data["kind"] = self.kind
        return data

    @property
    def is_finished(self) -> bool:
        """Whether it holds a finished run's results (its summary, nothing being written)."""
        return "summary.json" in self._manifest["files"] and not self._manifest["pending"]

    def _check_outputs(self) -> None:
        manifest = self._manifest
        for name in self.outputs:
            target = self.path / name
            if not (target.exists() or target.is_symlink()):
                continue
            if name == RECORDS:
                if _is_records_folder(target, manifest["records"]):
                    continue
                raise InputError(target, f"was not written by attentional; {_ADVICE}")
            if name in manifest["pending"]:
                continue
            if name not in manifest["files"] or target.is_symlink() or not target.is_file():
                raise InputError(target, f"was not written by attentional; {_ADVICE}")
            if _sha256(target) != manifest["files"][name]:
                raise InputError(target, f"has changed since attentional wrote it; {_ADVICE}")

    def _remove_leftovers(self) -> None:
        """Temporary files of this run's outputs, left by a run killed mid-write."""
        names = [name for name in self.outputs if name != RECORDS] + [MANIFEST_FILE]
        folders = [(self.path, lambda entry: any(is_temporary_of(entry, n) for n in names))]
        records = self.path / RECORDS
        if RECORDS in self.outputs and records.is_dir() and not records.is_symlink():
            folders.append((records, _is_record_temporary))
        for folder, is_leftover in folders:
            try:
                entries = [entry.name for entry in folder.iterdir()]
            except OSError as error:
                raise InputError(folder, f"cannot read it: {error.strerror or error}") from None
            for entry in entries:
                if is_leftover(entry):
                    with contextlib.suppress(FileNotFoundError):
                        (folder / entry).unlink()


_ADVICE = "move it away or use another --out"


def _empty_manifest(kind: str) -> dict[str, Any]:
    return FolderManifest(kind=kind).model_dump(mode="json")


def _is_record_temporary(file_name: str) -> bool:
    match = _RECORD_TEMPORARY.fullmatch(file_name)
    return match is not None and is_temporary_of(file_name, match["record"])


def _is_records_folder(path: Path, claimed: bool) -> bool:
    """A real folder that a run claimed for its records, or an empty one."""
    if path.is_symlink() or not path.is_dir():
        return False
    try:
        return claimed or not any(path.iterdir())
    except OSError as error:
        raise InputError(path, f"cannot read it: {error.strerror or error}") from None


def _sha256(path: Path) -> str:
    try:
        with path.open("rb") as handle:
            return hashlib.file_digest(handle, "sha256").hexdigest()
    except OSError as error:
        raise InputError(path, f"cannot read it: {error.strerror or error}") from None


@dataclass
class FinalWrites:
    """What :func:`final_writes` wrote as ``summary.json``, once its block has ended."""

    summary: SummaryModel | dict[str, Any] | None = None


@contextlib.contextmanager
def final_writes(
    folder: ResultsFolder,
    outputs: tuple[str, ...],
    config_toml: str,
    summary: SummaryModel | dict[str, Any] | Callable[[], SummaryModel],
) -> Iterator[FinalWrites]:
    """Around an experiment's final files: ``config.toml`` (its text), then ``summary.json``, last.

    ``summary`` is written by :func:`~attentional.summaries.files.write_summary`
    (a session's, still a plain mapping, as the same JSON); a callable is called for
    it once the block has written everything else (a summary of the files it wrote).

    ``summary.json`` is removed first and written last: a folder that holds it is
    finished, and its ``config.toml`` and every other file are those of the same run
    (a run stopped on the way, by a full disk say, leaves no summary, and running
    it again finishes it). ``config.toml`` is written only once every record is this
    configuration's.
    """
    out = folder.path
    written = FinalWrites()
    shown = folder.display.files() if folder.display is not None else contextlib.nullcontext()
    with shown, folder.writing(name for name in outputs if name != RECORDS):
        try:
            (out / "summary.json").unlink(missing_ok=True)
        except OSError as error:
            why = error.strerror or error
            raise InputError(out / "summary.json", f"cannot remove it: {why}") from None
        yield written
        write_text_atomic(out / "config.toml", config_toml)
        final = summary() if callable(summary) else summary
        written.summary = final
        if isinstance(final, SummaryModel):
            write_summary(out / "summary.json", final)
        else:
            write_json_atomic(out / "summary.json", final)
