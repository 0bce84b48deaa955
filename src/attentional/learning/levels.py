"""A folder of value maps, as ``attentional train`` writes it: its levels and its ``quality.json``.

A level is an iteration count or ``"exact"``; the folder holds each goal's
map at each level it was trained to (``{goal}-{level}.npz`` with its
sidecar, :mod:`.files`), and ``quality.json``: ``{goal: {level: {figure:
value}}}`` for the goto and collect maps. A folder holds the maps of one
layout only. Every way the folder can be wrong is one
:class:`~attentional.errors.InputError`.
"""

from __future__ import annotations

import json
from pathlib import Path

from attentional.errors import InputError, close_match, quoted
from attentional.inputs import read_json
from attentional.io import check_output, write_json_atomic
from attentional.learning.config import TrainingConfig
from attentional.learning.files import (
    EXACT,
    ValueMap,
    load_value_map,
    parse_value_map_file,
    value_map_paths,
)
from attentional.learning.joint import JOINT
from attentional.learning.subproblems import goal_names, need_of
from attentional.manifest import (
    VALUE_MAPS,
    FolderManifest,
    ValueMapsOrigin,
    inferred_kind,
    kind_words,
    read_manifest,
    write_manifest,
)
from attentional.world.config import WorldConfig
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
    avoid_mobj_horizon: int | None = None,
    world: WorldConfig | None = None,
) -> dict[str, ValueMap]:
    """Load every goal's map at one level (iterations or ``"exact"``) for ``layout``.

    Args:
        directory: Where ``attentional train`` wrote the maps.
        layout: The layout the maps must match.
        level: An iteration count or ``"exact"``.
        goals: The goals to load; all of :func:`~.subproblems.goal_names` by default.
        attention_range: The R the maps whose states depend on it must be built for.
        avoid_mobj_horizon: The horizon the ``avoid_mobj``-encoded maps must look ahead.
        world: The world the agent acts in: its needs' maps are loaded too, and each must
            have been made for its need's settings (:func:`check_need`).

    Raises:
        InputError: If any of them is missing or wrong.
    """
    wanted = goals if goals is not None else goal_names(layout, world)
    value_maps = {}
    for goal in wanted:
        npz_path, _ = value_map_paths(directory, goal, level)
        if str(level) == EXACT and not npz_path.exists():
            check_no_old_exact(npz_path.parent, npz_path)
        value_maps[goal] = load_value_map(
            npz_path, layout, goal, attention_range, avoid_mobj_horizon
        )
        if world is not None:
            check_need(value_maps[goal], npz_path, world)
    seeds = {value_map.seed: goal for goal, value_map in value_maps.items()} if value_maps else {}
    seeds.pop(None, None)
    if len(seeds) > 1:
        (one, first), (other, second) = sorted(seeds.items())[:2]
        raise InputError(
            directory,
            f"its value maps at level {level} are of two seeds ({first}: seed {one},"
            f" {second}: seed {other}); train them again into one folder with one --seed",
        )
    return value_maps


NEED_FIELDS = {
    "level": ("name", "capacity", "step_cost", "move_cost"),
    "cell": ("station", "reward"),
}
"""The settings of a need its boundary map (encoding ``level``) and its goto map (``cell``)
depend on."""


def check_need(value_map: ValueMap, path: Path, world: WorldConfig) -> None:
    """Refuse a need's map made for other settings of the need than ``world``'s.

    Raises:
        InputError: One line naming the file, the setting and both values.
    """
    need = need_of(value_map.goal, world)
    if need is None:
        return
    index = world.needs.index(need)
    wanted = need.model_dump(mode="json")
    made = value_map.need or {}
    for name in NEED_FIELDS.get(value_map.encoding, ()):
        if made.get(name) != wanted[name]:
            raise InputError(
                path,
                f"made for a need with {name} = {json.dumps(made.get(name))}, but"
                f" world.needs[{index}].{name} is {json.dumps(wanted[name])}: train it again"
                " with this world",
            )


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
    guess = " (did you mean exact?)" if close_match(text, [EXACT]) is not None else ""
    raise InputError(source, f"expected an iteration count or 'exact', not {text[:80]!r}{guess}")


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


NOT_ORIGIN = ("iterations", "snapshots", "vi_max_sweeps", "quality_reference", "quality_max_steps")
"""Training settings that give a folder's levels, bound a run or judge its maps, but change
no map: they may differ within one folder."""


def origin_of(layout: Layout, training: TrainingConfig, seed: int | None) -> ValueMapsOrigin:
    """What value maps trained with these settings are made with (``seed`` None: exact)."""
    settings = training.model_dump(mode="json")
    for name in NOT_ORIGIN:
        settings.pop(name, None)
    return ValueMapsOrigin(
        layout=layout.name, layout_hash=layout.content_hash(), seed=seed, training=settings
    )


def prepare_folder(
    directory: str | Path, layout: Layout, origin: ValueMapsOrigin | None = None
) -> QualityFile:
    """Make a folder ready for value maps of ``layout``; its ``quality.json``, to merge into.

    With ``origin``, the folder must hold value maps of the same origin only (one layout,
    one seed, one set of training settings, :func:`origin_of`) or none, and its manifest
    says so from now on (:mod:`attentional.manifest`).

    Raises:
        InputError: If it is a file, cannot be made, holds another kind of thing (a run's
            results), another layout's maps, maps of another seed or training, or a bad
            ``quality.json``.
    """
    folder = Path(directory)
    check_output(folder, folder=True)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        reason = error.strerror or error
        raise InputError(folder, f"cannot write the value maps: {reason}") from None
    manifest = read_manifest(folder, "write the value maps to another --out")
    if manifest is not None and manifest.kind != VALUE_MAPS:
        raise InputError(
            folder, f"holds {kind_words(manifest.kind)}; write the value maps to another --out"
        )
    if manifest is None and inferred_kind(folder) == "results":
        raise InputError(
            folder, f"holds {kind_words('results')}; write the value maps to another --out"
        )
    refuse_other_layouts(folder, layout)
    quality = QualityFile(folder)
    if origin is not None:
        before = manifest.value_maps if manifest is not None else _origin_of_files(folder)
        merged = origin if before is None else _same_origin(folder, before, origin)
        write_manifest(folder, FolderManifest(kind=VALUE_MAPS, value_maps=merged))
    return quality


def _origin_of_files(folder: Path) -> ValueMapsOrigin | None:
    """The origin of the maps of a folder written before manifests, read from their sidecars.

    Raises:
        InputError: If its learned maps are of two seeds (the folder mixes already).
    """
    seeds: dict[int, str] = {}
    found = None
    for sidecar in sorted(folder.glob("*.json")):
        parsed = parse_value_map_file(sidecar.with_suffix(".npz").name)
        if parsed is None or parsed[0] == JOINT:
            continue
        try:
            data = read_json(sidecar, "sidecar")
        except (FileNotFoundError, InputError):
            continue  # loading it later says what is wrong
        if not isinstance(data, dict) or not isinstance(data.get("training"), dict):
            continue
        seed = data.get("seed")
        if type(seed) is int:
            seeds.setdefault(seed, sidecar.name)
        if found is None or (type(seed) is int and found.seed is None):
            settings = {k: v for k, v in data["training"].items() if k not in NOT_ORIGIN}
            found = ValueMapsOrigin.model_construct(
                layout=str(data.get("layout", "")),
                layout_hash=str(data.get("layout_hash", "")),
                seed=seed if type(seed) is int else None,
                training=settings,
            )
    if len(seeds) > 1:
        named = ", ".join(f"{seed} ({name})" for seed, name in sorted(seeds.items())[:2])
        raise InputError(
            folder, f"holds value maps of several seeds, {named}: train into another --out"
        )
    return found


def _same_origin(folder: Path, before: ValueMapsOrigin, now: ValueMapsOrigin) -> ValueMapsOrigin:
    """The folder's origin once this run's maps are in; refused if they would mix."""
    if before.seed is not None and now.seed is not None and before.seed != now.seed:
        raise InputError(
            folder,
            f"holds value maps trained with seed {before.seed}; --seed {now.seed} would mix two"
            " seeds in one folder: write them to another --out",
        )
    for key in sorted(set(before.training) | set(now.training)):
        old, new = before.training.get(key), now.training.get(key)
        if old != new and not (key not in before.training or key not in now.training):
            raise InputError(
                folder,
                f"holds value maps trained with training.{key} = {json.dumps(old)}, this run has"
                f" {json.dumps(new)}: write them to another --out",
            )
    seed = before.seed if before.seed is not None else now.seed
    return now.model_copy(update={"seed": seed})
