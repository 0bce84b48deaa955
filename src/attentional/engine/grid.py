"""A sweep's grid: the ``[sweep]`` table of an experiment config, checked and expanded.

A sweep file is an experiment config (its ``[experiment]``, ``[world]``,
``[training]``, ``[agent]`` tables, all optional) with a ``[sweep]`` table
that maps field names to the values to try::

    [sweep]
    "agent.decay" = [0.1, 0.5, 0.9]
    "experiment.moving" = [5, 15]
    "experiment.layout" = ["fig2", "generated:3"]
    level = [1000000, "exact"]

Each key is ``section.field`` of the config (quoted: it holds a dot), or
``level``: the value maps a session acts with, an iteration count of
``training.checkpoints()`` or ``"exact"`` (default: the last learned level,
``training.iterations``). The grid is the product of the lists, the first key
varying slowest; every point runs ``experiment.simulations`` simulations,
simulation ``i`` with seed ``experiment.seed + i`` (the same worlds at every
point, so that points compare pair by pair). Every point is validated before
anything runs; a bad key or value is one line naming the ``[sweep]`` key.

With ``"experiment.layout" = "generated:seed"``, each simulation runs on a
generated layout of its own, ``generated:(seed + i)``, with its own exact maps
(``"generated:FAMILY:seed"``: a world family's, ``generated:FAMILY:(seed + i)``).
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from attentional.arbitration import check_rule
from attentional.errors import InputError, close_match, known_names, quoted
from attentional.inputs import load_toml, read_text
from attentional.learning.files import EXACT
from attentional.sessions.config import ExperimentConfig, validate_document
from attentional.sessions.simulation import check_inputs
from attentional.viz.tables import plural

TABLE = "sweep"
"""The name of the grid's table in a sweep file."""

LEVEL = "level"
"""The grid key of the value maps' level (not a config field)."""

CASE = "case"
"""The one grid key of a sweep of listed cases (:func:`sweep_of_cases`)."""

SIMULATIONS = "experiment.simulations"
"""The field a listed case may lower (its point runs the first seeds only)."""

NOT_SWEPT = {
    "experiment.simulations": "the seeds of every point are experiment.simulations",
    "experiment.seed": "the seeds of every point start at experiment.seed",
    "experiment.replicate_seed": "every point runs the same blocks of seeds",
    "experiment.bootstrap_resamples": "it changes no simulation (set it once)",
    "experiment.trace_simulation": "a sweep keeps no trace",
}
"""Fields a sweep does not vary, and why."""

CHECKED_INPUTS = {
    "experiment.layout",
    "experiment.goals",
    "experiment.without_goals",
    "experiment.value_map_factors",
    "experiment.ppo_policy",
}
"""Fields whose value names something read at a point (a file, a layout's value maps)."""

MAX_VALUES = 1000
"""The most values of one key."""

MAX_TASKS = 100_000
"""The most simulations of one sweep (grid points x ``experiment.simulations``)."""

MAX_POINTS = 10_000
"""The most grid points of one sweep."""


@dataclass(frozen=True)
class GridPoint:
    """One point of the grid.

    Attributes:
        index: Its place in the grid (the first key varying slowest).
        values: ``(key, value)`` of every grid key, in the order of ``[sweep]``.
        config: The experiment config at this point.
        level: The value maps' level its sessions use (``"exact"`` or an iteration count).
        simulations: Its simulations: the sweep's, or fewer for a case that says so.
    """

    index: int
    values: tuple[tuple[str, Any], ...]
    config: ExperimentConfig
    level: int | str
    simulations: int

    @property
    def seeds(self) -> dict[int, int]:
        """Every simulation's seed by its number, block by block (``RunConfig.seeds``)."""
        return self.config.experiment.seeds(self.simulations)


@dataclass(frozen=True)
class SimulationTask:
    """One simulation of a sweep: a grid point and a seed.

    Attributes:
        index: Its row in the sweep's table (point-major, in simulation order).
        point: The grid point's index.
        simulation: Its number at the point: ``i`` of the first block, 10000 + ``i`` of
            the second (:meth:`~attentional.sessions.config.RunConfig.seeds`).
        seed: ``experiment.seed + i``; in the second block, ``experiment.replicate_seed + i``.
    """

    index: int
    point: int
    simulation: int
    seed: int


@dataclass(frozen=True)
class Sweep:
    """A checked sweep: the base config, the grid's keys and values, every point.

    Attributes:
        base: The config without the grid (the file and ``--set``).
        axes: ``(key, values)`` of ``[sweep]``, in its order.
        points: Every grid point, in grid order.
        source: The file it was read from (for messages).
        cases: For a sweep of listed cases, each case's name and fields (else empty).
    """

    base: ExperimentConfig
    axes: tuple[tuple[str, tuple[Any, ...]], ...]
    points: tuple[GridPoint, ...]
    source: str = "<sweep>"
    cases: tuple[tuple[str, dict[str, Any]], ...] = ()

    @property
    def simulations(self) -> int:
        """Simulations per grid point and block (the most: a listed case may run fewer)."""
        return self.base.experiment.simulations

    @property
    def blocks(self) -> int:
        """Blocks of seeds: 2 with ``experiment.replicate_seed``, else 1."""
        return len(self.base.experiment.blocks())

    @property
    def size(self) -> int:
        """Simulations of the whole sweep."""
        return sum(len(point.seeds) for point in self.points)

    def grid(self) -> dict[str, list[Any]]:
        """The grid as JSON data: ``{key: [values]}`` in the order of ``[sweep]``."""
        return {key: list(values) for key, values in self.axes}

    def grid_keys(self) -> tuple[str, ...]:
        """The grid's keys, in the order of ``[sweep]``."""
        return tuple(key for key, _ in self.axes)

    def tasks(self) -> Iterator[SimulationTask]:
        """Every simulation, in table order."""
        per_point = self.simulations * self.blocks
        for point in self.points:
            for position, (simulation, seed) in enumerate(point.seeds.items()):
                index = point.index * per_point + position
                yield SimulationTask(index, point.index, simulation, seed)

    def settings(self) -> dict[str, Any]:
        """What identifies the sweep's records: the base config and the grid (JSON data)."""
        settings = {
            "config": self.base.model_dump(mode="json", exclude_none=True),
            "sweep": self.grid(),
        }
        if self.cases:
            settings["cases"] = {name: fields for name, fields in self.cases}
        return settings

    def to_toml(self) -> str:
        """The sweep as a file that runs it again: the resolved base config and ``[sweep]``."""
        grid = "".join(f"{json.dumps(key)} = {_toml_list(values)}\n" for key, values in self.axes)
        return f"{self.base.to_toml().rstrip()}\n\n[{TABLE}]\n{grid}"


def _toml_list(values: tuple[Any, ...]) -> str:
    import tomli_w

    return tomli_w.dumps({"v": list(values)}).split("=", 1)[1].strip()


def load_sweep(path: str | Path, overrides: list[str] | None = None) -> Sweep:
    """Read a sweep file, apply ``--set`` overrides to its base, check and expand its grid.

    Raises:
        InputError: ``FILE[:LINE:COL]: [sweep] "KEY" ...: what is wrong`` for a bad grid
            key or value, as :func:`~attentional.sessions.config.load_config` for the rest.
    """
    source = str(path)
    text = read_text(path, "sweep config")
    document = load_toml(text, source)
    grid = document.pop(TABLE, None)
    if grid is None:
        raise InputError(source, f"no [{TABLE}] table (the fields to vary and their values)")
    if not isinstance(grid, dict):
        raise InputError(source, f"{TABLE} must be a table of field names and lists of values")
    return sweep_of(document, grid, text, source, overrides or [])


def sweep_of(
    document: dict[str, Any],
    grid: dict[str, Any],
    text: str = "",
    source: str = "<sweep>",
    overrides: list[str] | None = None,
) -> Sweep:
    """A checked :class:`Sweep` from a config's tables and a ``[sweep]`` table.

    Raises:
        InputError: As :func:`load_sweep`.
    """
    overrides = overrides or []
    base = validate_document(document, text, source, overrides)
    if not grid:
        raise InputError(source, f"[{TABLE}] is empty: give at least one field and its values")
    overridden = {override.split("=", 1)[0].strip() for override in overrides}
    axes: list[tuple[str, tuple[Any, ...]]] = []
    for key, values in grid.items():
        where = _Where(key, text, source)
        _check_key(key, where, overridden)
        if not isinstance(values, list) or not values:
            where.fail(f"expected a non-empty array of values, found {quoted(values)}")
        if len(values) > MAX_VALUES:
            where.fail(f"{len(values)} values; at most {MAX_VALUES}")
        seen: list[Any] = []
        for value in values:
            if any(_same(value, other) for other in seen):
                where.fail(f"{quoted(value)} is listed more than once")
            seen.append(value)
            if key != LEVEL:  # the level is checked against each point's checkpoints
                _point(document, {key: value}, text, source, overrides, where.at(value))
        axes.append((key, tuple(values)))
    size = 1
    for _, values in axes:
        size *= len(values)
    if size > MAX_POINTS:
        raise InputError(source, f"[{TABLE}]: {size} grid points; at most {MAX_POINTS}")
    per_point = len(base.experiment.seeds())
    if size * per_point > MAX_TASKS:
        raise InputError(
            source,
            f"[{TABLE}]: {plural(size, 'grid point')} x"
            f" {plural(per_point, 'simulation')} is above"
            f" {MAX_TASKS} simulations",
        )
    _check_baseline(base, axes, source)
    points = []
    for index, combination in enumerate(itertools.product(*(values for _, values in axes))):
        values = tuple(zip((key for key, _ in axes), combination, strict=True))
        where = _Where(", ".join(f"{json.dumps(k)} = {quoted(v)}" for k, v in values), text, source)
        points.append(_grid_point(index, values, values, document, base, where, overrides))
    return Sweep(base, tuple(axes), tuple(points), source)


def sweep_of_cases(
    document: dict[str, Any], cases: list[tuple[str, dict[str, Any]]], source: str = "<sweep>"
) -> Sweep:
    """A sweep whose points are listed rather than crossed: one per named case.

    An experiment whose rows change one thing at a time (the ablations) is such a
    sweep. Each case gives the fields it sets (``section.field``, and ``level``);
    its point's values are ``(("case", NAME), *fields)``; the grid has one key,
    ``case``, the names in order. A case may set ``experiment.simulations`` to at
    most the document's: it runs the first of the seeds only.

    Raises:
        InputError: Naming the case and what is wrong with it.
    """
    base = validate_document(document, "", source, [])
    names = [name for name, _ in cases]
    if not cases or len(set(names)) != len(names):
        raise InputError(source, "cases must be given, each with a name of its own")
    points = []
    for index, (name, fields) in enumerate(cases):
        where = _Where(f"{CASE} = {json.dumps(name)}", "", source)
        for key in fields:
            if key != SIMULATIONS:
                _check_key(key, _Where(key, "", source), set())
        simulations = fields.get(SIMULATIONS, base.experiment.simulations)
        if type(simulations) is not int or not 1 <= simulations <= base.experiment.simulations:
            where.fail(
                f"{SIMULATIONS}: expected 1 to {base.experiment.simulations} (the sweep's),"
                f" found {quoted(simulations)}"
            )
        values = ((CASE, name), *fields.items())
        points.append(_grid_point(index, values, tuple(fields.items()), document, base, where, []))
    return Sweep(base, ((CASE, tuple(names)),), tuple(points), source, tuple(cases))


def _grid_point(
    index: int,
    values: tuple[tuple[str, Any], ...],
    fields: tuple[tuple[str, Any], ...],
    document: dict[str, Any],
    base: ExperimentConfig,
    where: _Where,
    overrides: list[str],
) -> GridPoint:
    """Point ``index``: its config (``fields`` laid over the file's) and its level, checked."""
    settings = {key: value for key, value in fields if key != LEVEL}
    text, source = where.text, where.source
    config = _point(document, settings, text, source, overrides, where) if settings else base
    level = dict(fields).get(LEVEL, config.training.iterations)
    if level != EXACT and (type(level) is not int or level not in config.training.checkpoints()):
        known = ", ".join([*(str(c) for c in config.training.checkpoints()), f'"{EXACT}"'])
        _Where(LEVEL, text, source).at(level).fail(f"not a level of the training ({known})")
    return GridPoint(index, values, config, level, config.experiment.simulations)


def _check_baseline(
    base: ExperimentConfig, axes: list[tuple[str, tuple[Any, ...]]], source: str
) -> None:
    """``compare.baseline`` names grid keys and one of each key's values."""
    known = dict(axes)
    for key, value in base.compare.baseline.items():
        if key not in known:
            match = close_match(key, known)
            hint = f" (did you mean {match}?)" if match else f" (grid keys: {', '.join(known)})"
            raise InputError(source, f"compare.baseline: {quoted(key)} is not a grid key{hint}")
        if not any(_same(value, other) for other in known[key]):
            values = ", ".join(quoted(v) for v in known[key])
            raise InputError(
                source,
                f"compare.baseline: {key} = {quoted(value)} is not one of its values ({values})",
            )


def baseline_of(sweep: Sweep, point: GridPoint) -> GridPoint:
    """The point ``point`` is paired with: its values, but ``compare.baseline``'s."""
    wanted = dict(point.values)
    wanted.update(sweep.base.compare.baseline)
    for other in sweep.points:
        if all(_same(value, wanted[key]) for key, value in other.values):
            return other
    raise AssertionError("every combination of the grid's values is a point")


def _same(a: Any, b: Any) -> bool:
    return type(a) is type(b) and a == b


def _check_key(key: str, where: _Where, overridden: set[str]) -> None:
    if key == LEVEL:
        return
    if key.count(".") != 1:
        where.fail(f"expected section.field (one dot) or {LEVEL}")
    section, name = key.split(".")
    fields = ExperimentConfig.model_fields
    if section not in fields:
        where.fail(f"unknown section {quoted(section)}{known_names(section, fields, 'sections')}")
    model = fields[section].annotation
    known = getattr(model, "model_fields", {})
    if name not in known:
        match = close_match(name, known)
        hint = f" (did you mean {section}.{match}?)" if match is not None else ""
        where.fail(f"unknown field {quoted(name)} of [{section}]{hint}")
    if key in NOT_SWEPT:
        where.fail(f"cannot be swept: {NOT_SWEPT[key]}")
    if key in overridden:
        where.fail(f"is also given by --set {key}; give one of them")


def _point(
    document: dict[str, Any],
    fields: dict[str, Any],
    text: str,
    source: str,
    overrides: list[str],
    where: _Where,
) -> ExperimentConfig:
    """The config with ``fields`` laid over the file's tables, or the fault named by ``where``."""
    laid = {
        key: dict(value) if isinstance(value, dict) else value for key, value in document.items()
    }
    for key, value in fields.items():
        section, name = key.split(".")
        table = laid.setdefault(section, {})
        if not isinstance(table, dict):
            where.fail(f"[{section}] is not a table in the file")
        table[name] = value
    try:
        config = validate_document(laid, "", source, overrides)
        if "agent.rule" in fields:
            check_rule(config.agent.rule, "agent.rule")
        if CHECKED_INPUTS & set(fields):
            check_inputs(config)  # the file is read, and a bad one named, here
        return config
    except InputError as error:
        message = error.message
        for key in fields if len(fields) == 1 and "=" not in where.key else ():
            # The grid key names it already; a case names several, so they stay.
            message = message.removeprefix(f"{key}: ").removeprefix(f"{key.split('.')[1]}: ")
        where.fail(message)
    raise AssertionError("unreachable")


class _Where:
    """Where a grid fault is: the ``[sweep]`` key (its line in the file) and the value."""

    def __init__(self, key: str, text: str, source: str, value: str = "") -> None:
        self.key, self.text, self.source, self.value = key, text, source, value

    def at(self, value: Any) -> _Where:
        return _Where(self.key, self.text, self.source, f" = {quoted(value)}")

    def fail(self, message: str) -> None:
        line, col = _line_of(self.text, self.key)
        label = self.key if "=" in self.key else json.dumps(self.key)
        raise InputError(self.source, f"[{TABLE}] {label}{self.value}: {message}", line, col)


def _line_of(text: str, key: str) -> tuple[int | None, int | None]:
    """The 1-based line and column of ``key = ...`` inside ``[sweep]`` (None if not found)."""
    inside = False
    pattern = re.compile(rf"""^\s*(?:"{re.escape(key)}"|'{re.escape(key)}'|{re.escape(key)})\s*=""")
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if stripped.startswith("["):
            inside = stripped.split("#", 1)[0].strip() == f"[{TABLE}]"
            continue
        if inside and pattern.match(line):
            return number, len(line) - len(line.lstrip()) + 1
    return None, None
