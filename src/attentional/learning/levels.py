"""A folder of value maps, as ``attentional train`` writes it: its levels and its ``quality.json``.

A level is an iteration count or ``"exact"``; the folder holds each goal's
map at each level it was trained to (``{goal}-{level}.npz`` with its
sidecar, :mod:`.files`), and ``quality.json``: ``{goal: {level: {figure:
value}}}`` for the goto and collect maps. A folder holds the maps of one
layout only. Every way the folder can be wrong is one
:class:`~attentional.errors.InputError`.
"""

from __future__ import annotations

from pathlib import Path

from attentional.errors import InputError, quoted
from attentional.inputs import read_json
from attentional.io import check_output, write_json_atomic
from attentional.learning.files import (
    EXACT,
    ValueMap,
    load_value_map,
    parse_value_map_file,
    value_map_paths,
)
from attentional.learning.joint import JOINT
from attentional.learning.subproblems import goal_names
from attentional.world.layout import Layout

Level = int | str
"""An iteration count, or ``"exact"``."""
QUALITY_FILE = "quality.json"
MAX_QUALITY_BYTES = 16 << 20
"""The largest ``quality.json`` read, bytes (a goal and level take about 60)."""
Quality = dict[str, dict[str, dict[str, float | None]]]
"""``{goal: {level: {"greedy_success": ..., "path_ratio": ...}}}``."""


OLD_EXACT = "optimal"
"""The exact level's name in files of older versions (refused with a hint)."""


def check_no_old_exact(directory: str | Path, where: str | Path | None = None) -> None:
    """Refuse a folder whose exact value maps carry the old name ``{goal}-optimal.npz``.

    Raises:
        InputError: One line naming ``where`` (default: the folder) when such a file is there.
    """
    folder = Path(directory)
    if folder.is_dir() and any(folder.glob(f"*-{OLD_EXACT}.npz")):
        raise InputError(
            where if where is not None else folder,
            f"holds exact value maps named *-{OLD_EXACT}.npz by an older version"
            " (they are now *-exact.npz): run `attentional train --exact` again",
        )


def load_level(
    directory: str | Path,
    layout: Layout,
    level: int | str,
    goals: list[str] | None = None,
    attention_range: int | None = None,
) -> dict[str, ValueMap]:
    """Load every goal's map at one level (iterations or ``"exact"``) for ``layout``.

    Args:
        directory: Where ``attentional train`` wrote the maps.
        layout: The layout the maps must match.
        level: An iteration count or ``"exact"``.
        goals: The goals to load; all of :func:`~.subproblems.goal_names` by default.
        attention_range: The R the maps whose states depend on it must be built for.

    Raises:
        InputError: If any of them is missing or wrong.
    """
    wanted = goals if goals is not None else goal_names(layout)
    value_maps = {}
    for goal in wanted:
        npz_path, _ = value_map_paths(directory, goal, level)
        if str(level) == EXACT and not npz_path.exists():
            check_no_old_exact(npz_path.parent, npz_path)
        value_maps[goal] = load_value_map(npz_path, layout, goal, attention_range)
    return value_maps


def available_levels(directory: str | Path) -> list[Level]:
    """The levels of the value maps in a folder: iteration counts ascending, then ``exact``.

    The joint policy's tables (``joint-*.npz``, :mod:`.joint_files`) are not levels:
    they go with the separate maps' levels.

    Raises:
        InputError: If there is no such folder.
    """
    folder = Path(directory)
    if not folder.is_dir():
        raise InputError(folder, "no such folder of value maps")
    found: set[Level] = set()
    for path in folder.iterdir():
        parsed = parse_value_map_file(path.name)
        if parsed is not None and parsed[0] != JOINT:
            found.add(parsed[1])
    counts = sorted(level for level in found if isinstance(level, int))
    return [*counts, *([EXACT] if EXACT in found else [])]


def default_level(directory: str | Path) -> Level:
    """The largest iteration count in the folder, or ``exact`` when it holds only exact maps.

    Raises:
        InputError: If the folder holds no value maps.
    """
    levels = available_levels(directory)
    if not levels:
        check_no_old_exact(directory)
        raise InputError(directory, "holds no value maps (run `attentional train` first)")
    counts = [level for level in levels if isinstance(level, int)]
    return counts[-1] if counts else EXACT


def parse_level(text: str, source: str = "--level") -> Level:
    """``exact`` or a positive iteration count, from text.

    Raises:
        InputError: Naming ``source`` for anything else.
    """
    if text == EXACT:
        return text
    if text.isascii() and text.isdigit() and int(text) > 0:
        return int(text)
    raise InputError(source, f"expected an iteration count or 'exact', not {text[:80]!r}")


def choose_level(directory: str | Path, wanted: Level | None = None) -> Level:
    """The level to load from a folder: ``wanted``, which it must hold, or its default.

    Raises:
        InputError: If the folder holds no maps at that level (naming the levels it holds).
    """
    chosen = wanted if wanted is not None else default_level(directory)
    levels = available_levels(directory)
    if chosen not in levels:
        if chosen == EXACT:
            check_no_old_exact(directory)
        known = ", ".join(str(level) for level in levels) or "none"
        raise InputError(
            directory, f"holds no value maps at level {chosen} (levels there: {known})"
        )
    return chosen


def read_quality(path: str | Path) -> Quality:
    """An existing ``quality.json`` to merge into (empty if absent).

    Raises:
        InputError: If it exists but is not a quality file.
    """
    path = Path(path)
    try:
        data = read_json(path, "quality file", MAX_QUALITY_BYTES)
    except FileNotFoundError:
        return {}
    except InputError as error:
        message = f"{error.message}; move it away or choose another --out"
        raise InputError(path, message, error.line, error.col) from None
    if not _is_quality(data):
        raise InputError(path, "not a quality file ({goal: {level: {figure: number}}})")
    return data


def _is_quality(data: object) -> bool:
    def is_figure(value: object) -> bool:
        return value is None or (isinstance(value, int | float) and not isinstance(value, bool))

    return isinstance(data, dict) and all(
        isinstance(levels, dict)
        and all(
            isinstance(figures, dict) and all(is_figure(v) for v in figures.values())
            for figures in levels.values()
        )
        for levels in data.values()
    )


def refuse_other_layouts(directory: str | Path, layout: Layout) -> None:
    """Refuse a folder that holds value maps of another layout (they would mix in quality.json).

    Raises:
        InputError: Naming the folder, the other layout and one of its files.
    """
    folder = Path(directory)
    for sidecar in sorted(folder.glob("*.json")):
        if sidecar.name == QUALITY_FILE:
            continue
        try:
            made_for = read_json(sidecar, "sidecar")
        except (FileNotFoundError, InputError):
            continue  # not a readable sidecar: loading it later says what is wrong
        if isinstance(made_for, dict) and made_for.get("layout_hash") not in (
            None,
            layout.content_hash(),
        ):
            raise InputError(
                folder,
                f"holds value maps of layout {quoted(made_for.get('layout'))} ({sidecar.name}); "
                f"write the value maps of {layout.name!r} to another --out",
            )


class QualityFile:
    """A folder's ``quality.json``, read (and checked) before anything is written.

    Args:
        directory: The folder of value maps.

    Raises:
        InputError: If the file is there but is not a quality file.
    """

    def __init__(self, directory: str | Path) -> None:
        self.path = Path(directory) / QUALITY_FILE
        self.quality = read_quality(self.path)

    def record(self, goal: str, level: str, figures: dict[str, float | None]) -> None:
        """Set a goal's figures at a level (other goals and levels are kept)."""
        self.quality.setdefault(goal, {})[level] = figures

    def save(self) -> None:
        """Write the file (atomically)."""
        write_json_atomic(self.path, self.quality)


def prepare_folder(directory: str | Path, layout: Layout) -> QualityFile:
    """Make a folder ready for value maps of ``layout``; its ``quality.json``, to merge into.

    Raises:
        InputError: If it is a file, cannot be made, holds another layout's maps or a
            bad ``quality.json``.
    """
    folder = Path(directory)
    check_output(folder, folder=True)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        reason = error.strerror or error
        raise InputError(folder, f"cannot write the value maps: {reason}") from None
    refuse_other_layouts(folder, layout)
    return QualityFile(folder)
