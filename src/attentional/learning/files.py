"""Value-map files: ``{goal}-{iterations}.npz``, ``{goal}-exact.npz``, JSON sidecars (SPEC 2).

The ``.npz`` holds one array, ``q`` (float64, states x actions), and is
read with ``allow_pickle=False``. The sidecar of the same stem records where
the value map comes from: goal, layout name and layout hash, iterations, seed,
alpha, gamma, epsilon, package version, the state encoding, the full
training settings, the attention range R and the horizon of the maps whose
states or values depend on them, the need of a need's map (``world.needs``:
its boundary map and the goto map to its station; left out for every other
map), and a SHA-256 of ``q`` that ties the two files together.
Both are written atomically (the ``.npz`` first). Every way a pair can be
wrong on loading (missing, truncated, corrupt, object arrays, another
layout, a mixed-up pair, another R or horizon than the agent's) is one
:class:`~attentional.errors.InputError`.
"""

from __future__ import annotations

import hashlib
import re
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    ValidationError,
    model_serializer,
    model_validator,
)

from attentional.errors import InputError, quoted
from attentional.inputs import NPZ_ERRORS, read_json, validation_error
from attentional.io import atomic_path, write_json_atomic
from attentional.learning.config import MAX_MOBJ_HORIZON, ONE_STEP_HORIZON
from attentional.learning.states import (
    DEFAULT_ATTENTION_RANGE,
    MOBJ_ENCODING,
    WINDOW_ENCODINGS,
    window,
)
from attentional.npz import npy_header
from attentional.world.layout import Layout

FORMAT: Literal["attentional-value-map/1"] = "attentional-value-map/1"
EXACT = "exact"
"""The level name of exact value maps, in file names and in ``quality.json``."""
Method = Literal["q_learning", "value_iteration", "immediate_reward"]
MAX_Q = 1e15
"""The largest magnitude of a value read: rewards are at most 10^5 a step and
discounted (gamma < 1), so a map's values stay far below it; beyond it, numpy's
arithmetic would overflow."""


@dataclass(frozen=True, eq=False)
class ValueMap:
    """A goal's Q table and where it comes from.

    Read ``Q(state, action)`` as ``value_map.q[state, action]``, with the
    state numbered by the encoder of :mod:`attentional.learning.states` that
    ``encoding`` names.

    Attributes:
        goal: The value map's name, e.g. ``"goto_B"``.
        q: ``(num_states, num_actions)`` float64, read-only.
        encoding: The state encoding (``"cell"``, ``"sobj_mask"``, ...).
        layout_name: The layout's name.
        layout_hash: :meth:`Layout.content_hash` of the layout it was made for.
        iterations: Training iterations; None for an exact map.
        seed: The training seed; None for an exact map.
        method: ``"q_learning"``, ``"value_iteration"`` or ``"immediate_reward"``.
        alpha: Step size of training.
        gamma: Discount.
        epsilon: Exploration of training.
        version: Package version that made it.
        layout_source: Where the layout was read from (a shipped name or a path).
        training: All training settings, as a dict.
        attention_range: R its states are built for (``avoid_minus``, ``avoid_mobj``:
            :data:`~attentional.learning.states.WINDOW_ENCODINGS`); None for the maps whose
            states do not depend on R.
        avoid_mobj_horizon: Steps an ``avoid_mobj``-encoded map looks ahead
            (``training.avoid_mobj_horizon``: 1, SPEC 2's one-step map, or k); None for
            the other maps.
        need: The settings of the need (a ``world.needs`` entry, as JSON) a need's
            boundary map or the goto map to its station was made for; None for the
            other maps.
    """

    goal: str
    q: np.ndarray
    encoding: str
    layout_name: str
    layout_hash: str
    iterations: int | None
    seed: int | None
    method: Method
    alpha: float
    gamma: float
    epsilon: float
    version: str
    layout_source: str = ""
    training: dict[str, Any] = field(default_factory=dict)
    attention_range: int | None = None
    avoid_mobj_horizon: int | None = None
    need: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        q = np.array(self.q, dtype=np.float64)
        q.setflags(write=False)
        object.__setattr__(self, "q", q)

    @property
    def level(self) -> str:
        """``"250000"`` for a learned map, ``"exact"`` for an exact one."""
        return EXACT if self.iterations is None else str(self.iterations)

    @property
    def stem(self) -> str:
        """The file stem, e.g. ``goto_B-250000``."""
        return value_map_stem(self.goal, self.level)

    @property
    def num_states(self) -> int:
        """Rows of the Q table."""
        return int(self.q.shape[0])

    @property
    def num_actions(self) -> int:
        """Columns of the Q table."""
        return int(self.q.shape[1])


class _Sidecar(BaseModel):
    """The sidecar's fields, validated on loading."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)

    format: Literal["attentional-value-map/1"]
    goal: str = Field(max_length=200)
    encoding: str = Field(max_length=200)
    layout: str = Field(max_length=4096)
    layout_source: str = Field(max_length=4096)
    layout_hash: str = Field(max_length=128)
    iterations: int | None = Field(ge=1)
    seed: int | None = Field(ge=0)
    method: Method
    alpha: float = Field(gt=0.0, le=1.0)
    gamma: float = Field(ge=0.0, lt=1.0)
    epsilon: float = Field(ge=0.0, le=1.0)
    version: str = Field(max_length=200)
    num_states: int = Field(gt=0)
    num_actions: int = Field(gt=0)
    q_sha256: str = Field(pattern=r"^[0-9a-f]{64}$")
    training: dict[str, Any]
    attention_range: int | None = None
    """R of a window encoding; absent in files of older versions (all built for R = 3)."""
    avoid_mobj_horizon: int | None = Field(None, ge=ONE_STEP_HORIZON, le=MAX_MOBJ_HORIZON)
    """Horizon of an ``avoid_mobj`` map; absent in files of older versions (all one-step)."""
    need: dict[str, Any] | None = None
    """The need of a need's map (boundary or goto to its station); absent for every other map."""

    @model_serializer(mode="wrap")
    def _without_need(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        # The sidecar of a map that is no need's is written as before needs existed.
        data: dict[str, Any] = handler(self)
        if data.get("need") is None:
            data.pop("need", None)
        return data

    @model_validator(mode="after")
    def _learned_or_exact(self) -> _Sidecar:
        """A learned map has its iterations and seed; an exact one neither (SPEC 2)."""
        is_learned = self.method == "q_learning"
        if is_learned and (self.iterations is None or self.seed is None):
            raise ValueError("iterations: a learned map (q_learning) has its iterations and seed")
        if not is_learned and (self.iterations is not None or self.seed is not None):
            raise ValueError(
                f"iterations: an exact map ({self.method}) has no iterations and no seed"
            )
        return self


def _q_digest(q: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(q, dtype=np.float64).tobytes()).hexdigest()


def value_map_stem(goal: str, level: int | str) -> str:
    """The file stem of a goal's map at a level: ``goto_B-250000``, ``goto_B-exact``."""
    return f"{goal}-{level}"


_VALUE_MAP_FILE = re.compile(rf"^(?P<goal>.+)-(?P<level>[1-9][0-9]*|{EXACT})\.npz$")


def parse_value_map_file(name: str) -> tuple[str, int | str] | None:
    """``(goal, level)`` of a value-map file name (inverse of :func:`value_map_paths`), or None.

    The level is an iteration count (int) or ``"exact"``; ``goto_B-250000.npz`` gives
    ``("goto_B", 250000)``.
    """
    match = _VALUE_MAP_FILE.match(name)
    if match is None:
        return None
    level = match.group("level")
    return match.group("goal"), (EXACT if level == EXACT else int(level))


def value_map_paths(directory: str | Path, goal: str, level: int | str) -> tuple[Path, Path]:
    """The ``.npz`` and ``.json`` paths of a goal's map at a level (iterations or ``"exact"``)."""
    stem = value_map_stem(goal, level)
    return Path(directory) / f"{stem}.npz", Path(directory) / f"{stem}.json"


def save_value_map(value_map: ValueMap, directory: str | Path) -> Path:
    """Write a map's ``.npz`` and sidecar into ``directory`` (atomically, ``.npz`` first).

    Returns:
        The ``.npz`` path.
    """
    npz_path, json_path = value_map_paths(directory, value_map.goal, value_map.level)
    with atomic_path(npz_path, suffix=".npz") as tmp, tmp.open("wb") as handle:
        np.savez(handle, q=value_map.q)
    sidecar = _Sidecar(
        format=FORMAT,
        goal=value_map.goal,
        encoding=value_map.encoding,
        layout=value_map.layout_name,
        layout_source=value_map.layout_source,
        layout_hash=value_map.layout_hash,
        iterations=value_map.iterations,
        seed=value_map.seed,
        method=value_map.method,
        alpha=value_map.alpha,
        gamma=value_map.gamma,
        epsilon=value_map.epsilon,
        version=value_map.version,
        num_states=value_map.num_states,
        num_actions=value_map.num_actions,
        q_sha256=_q_digest(value_map.q),
        training=value_map.training,
        attention_range=value_map.attention_range,
        avoid_mobj_horizon=value_map.avoid_mobj_horizon,
        need=value_map.need,
    )
    write_json_atomic(json_path, sidecar.model_dump(mode="json"))
    return npz_path


def _read_sidecar(json_path: Path) -> _Sidecar:
    try:
        data = read_json(json_path, "sidecar")
    except FileNotFoundError:
        raise InputError(
            json_path, "missing sidecar (every value map has a .json of the same stem)"
        ) from None
    if not isinstance(data, dict):
        raise InputError(json_path, "not a value-map sidecar (a JSON object of fields)")
    if "map" in data and "layout" not in data:
        raise InputError(
            json_path,
            "sidecar key 'map' is now 'layout' (a file of an older version:"
            " run `attentional train` again)",
        )
    try:
        return _Sidecar.model_validate(data)
    except ValidationError as error:
        raise validation_error(error, json_path) from None


def _corrupt(npz_path: Path, error: Exception) -> InputError:
    reason = str(error)[:80]
    return InputError(
        npz_path, f"truncated or corrupt .npz file ({type(error).__name__}: {reason})"
    )


_NPY_MAGIC = b"\x93NUMPY"
_ZIP_MAGIC = b"PK\x03\x04"


def _read_q(npz_path: Path, shape: tuple[int, int]) -> np.ndarray:
    """The ``q`` array of an ``.npz``, its header checked against ``shape`` before it is read.

    Nothing is allocated from a size the file claims: the header (dtype, shape)
    must say a float64 array of the sidecar's shape, and the member must be
    stored uncompressed (as :func:`save_value_map` writes it) and fit in the
    file, before the array's bytes are read.
    """
    try:
        with npz_path.open("rb") as handle:
            start = handle.read(len(_NPY_MAGIC))
            if start.startswith(_NPY_MAGIC):
                raise InputError(npz_path, "not an .npz archive (a bare .npy array)")
            if not start.startswith(_ZIP_MAGIC):
                raise InputError(
                    npz_path, "not an .npz archive (nor an array file; pickles are refused)"
                )
            handle.seek(0)
            with zipfile.ZipFile(handle) as archive:
                members = archive.infolist()
                names = sorted(member.filename.removesuffix(".npy") for member in members)
                if names != ["q"] or members[0].filename != "q.npy":
                    raise InputError(
                        npz_path, f"holds arrays {names}; a value map holds exactly one, 'q'"
                    )
                member = members[0]
                if member.compress_type != zipfile.ZIP_STORED:
                    raise InputError(npz_path, "holds a compressed array (value maps are stored)")
                if member.file_size > npz_path.stat().st_size:
                    raise InputError(npz_path, "its archive claims more bytes than the file holds")
                with archive.open(member) as array_file:
                    return _read_checked_array(npz_path, array_file, shape, member.file_size)
    except InputError:
        raise
    except NPZ_ERRORS as error:
        raise _corrupt(npz_path, error) from None


def _read_checked_array(
    npz_path: Path, array_file: Any, shape: tuple[int, int], size: int
) -> np.ndarray:
    """Read an ``.npy`` stream of ``size`` bytes whose header must announce ``shape`` float64."""
    found = npy_header(array_file)
    if found is None:
        raise InputError(npz_path, "an .npy format version numpy cannot read is not supported")
    claimed, fortran_order, dtype = found
    if dtype.hasobject:
        raise InputError(
            npz_path, "holds object (pickled) data; value maps are plain float arrays (refused)"
        )
    if dtype != np.dtype("<f8") or len(claimed) != 2:
        raise InputError(npz_path, f"'q' is a {len(claimed)}-d {dtype} array; expected 2-d float64")
    if tuple(claimed) != shape:
        raise InputError(npz_path, f"'q' has shape {tuple(claimed)}, its sidecar says {shape}")
    count = shape[0] * shape[1]
    if count * 8 > size:
        raise InputError(npz_path, "truncated or corrupt .npz file (the array is cut short)")
    data = array_file.read(count * 8)
    if len(data) != count * 8:
        raise InputError(npz_path, "truncated or corrupt .npz file (the array is cut short)")
    q = np.frombuffer(data, dtype="<f8", count=count)
    return q.reshape(shape, order="F" if fortran_order else "C")


def load_value_map(
    path: str | Path,
    layout: Layout | None = None,
    goal: str | None = None,
    attention_range: int | None = None,
    avoid_mobj_horizon: int | None = None,
) -> ValueMap:
    """Load a map pair, checking it from end to end.

    Args:
        path: The ``.npz`` (or its ``.json`` sidecar, or the stem).
        layout: If given, the map must have been made for this layout.
        goal: If given, the map must be this goal's.
        attention_range: If given, a map whose states depend on R must be built for this R
            (the agent's ``agent.attention_range``).
        avoid_mobj_horizon: If given, an ``avoid_mobj``-encoded map must look this many
            steps ahead (the agent's ``agent.avoid_mobj_horizon``).

    Raises:
        InputError: One line naming the file and what is wrong.
    """
    path = Path(path)
    stem = path.with_suffix("") if path.suffix in (".npz", ".json") else path
    npz_path, json_path = stem.with_name(stem.name + ".npz"), stem.with_name(stem.name + ".json")
    if not npz_path.is_file():
        raise InputError(
            npz_path, "no such value-map file" if not npz_path.exists() else "not a file"
        )
    sidecar = _read_sidecar(json_path)
    q = _read_q(npz_path, (sidecar.num_states, sidecar.num_actions))
    if _q_digest(q) != sidecar.q_sha256:
        raise InputError(
            npz_path, "contents do not match the sidecar's checksum (corrupt or mixed-up files)"
        )
    if not np.all(np.isfinite(q)):
        raise InputError(npz_path, "'q' holds NaN or infinite values")
    if q.size and float(np.abs(q).max()) > MAX_Q:
        raise InputError(npz_path, f"'q' holds values beyond +-{MAX_Q:g} (no map reaches them)")
    named = parse_value_map_file(npz_path.name)
    level = EXACT if sidecar.iterations is None else sidecar.iterations
    if named is not None and named[1] != level:
        raise InputError(
            json_path,
            f"iterations: the sidecar says level {level}, its file name {named[1]}"
            " (mixed-up or edited files)",
        )
    if layout is not None and sidecar.layout_hash != layout.content_hash():
        raise InputError(
            npz_path,
            f"made for layout {quoted(sidecar.layout)} (hash {sidecar.layout_hash[:12]}), "
            f"not for {layout.name!r} (hash {layout.content_hash()[:12]})",
        )
    if goal is not None and sidecar.goal != goal:
        raise InputError(npz_path, f"is the map of {quoted(sidecar.goal)}, not of {goal!r}")
    built_for = _attention_range(npz_path, sidecar)
    if attention_range is not None and built_for not in (None, attention_range):
        raise InputError(
            npz_path,
            f"built for attention range R = {built_for}, but the agent's R is {attention_range}"
            f" (agent.attention_range): train it with training.attention_range = {attention_range}",
        )
    horizon = _mobj_horizon(sidecar)
    if avoid_mobj_horizon is not None and horizon not in (None, avoid_mobj_horizon):
        raise InputError(
            npz_path,
            f"is a {_horizon_words(horizon)} avoid_mobj map, but the agent acts with"
            f" {_horizon_words(avoid_mobj_horizon)} maps (agent.avoid_mobj_horizon ="
            f" {avoid_mobj_horizon}): train it with training.avoid_mobj_horizon ="
            f" {avoid_mobj_horizon}",
        )
    return ValueMap(
        goal=sidecar.goal,
        q=q,
        encoding=sidecar.encoding,
        layout_name=sidecar.layout,
        layout_hash=sidecar.layout_hash,
        iterations=sidecar.iterations,
        seed=sidecar.seed,
        method=sidecar.method,
        alpha=sidecar.alpha,
        gamma=sidecar.gamma,
        epsilon=sidecar.epsilon,
        version=sidecar.version,
        layout_source=sidecar.layout_source,
        training=sidecar.training,
        attention_range=built_for,
        avoid_mobj_horizon=horizon,
        need=sidecar.need,
    )


def _mobj_horizon(sidecar: _Sidecar) -> int | None:
    """The horizon of an ``avoid_mobj``-encoded map (1 when an older sidecar does not say)."""
    if sidecar.encoding != MOBJ_ENCODING:
        return None
    return ONE_STEP_HORIZON if sidecar.avoid_mobj_horizon is None else sidecar.avoid_mobj_horizon


def _horizon_words(horizon: int) -> str:
    return "one-step" if horizon == ONE_STEP_HORIZON else f"{horizon}-step"


def _attention_range(npz_path: Path, sidecar: _Sidecar) -> int | None:
    """R of a map whose states depend on it (R = 3 when an older sidecar does not say)."""
    if sidecar.encoding not in WINDOW_ENCODINGS:
        return None
    built_for = sidecar.attention_range
    if built_for is None:
        built_for = DEFAULT_ATTENTION_RANGE
    try:
        seen = window(built_for)
    except ValueError as error:
        raise InputError(npz_path.with_suffix(".json"), f"attention_range: {error}") from None
    rows = seen.num_minus_states if sidecar.encoding == "minus_offset" else seen.num_mobj_states
    if sidecar.num_states != rows:
        raise InputError(
            npz_path,
            f"has {sidecar.num_states} states, but a {sidecar.encoding} map of R = {built_for}"
            f" has {rows}",
        )
    return built_for
