"""A session trace as one self-contained HTML page: the replay viewer.

The page carries its script, styles and data inline and loads nothing else
(its Content-Security-Policy forbids any request). The trace's arrays are
packed compactly: integer series as int8 steps from one value to the next
when they fit (positions, moving objects), otherwise in the smallest integer
type; attention and priority as 16-bit fractions of their range; everything
concatenated, deflated and base64-encoded. The browser inflates it once with
its own ``DecompressionStream`` and draws each frame on a ``<canvas>`` from
the arrays, so a long session with many moving objects plays smoothly.

Arrays follow the session trace of version 2 (SPEC 3.6): ``(steps, ...)``
per step, ``(steps, goals)`` per goal, and ``(steps, needs)`` for the levels of
the needs beside energy (SPEC 1.8), which the page shows as one bar each under
the energy's.
"""

from __future__ import annotations

import base64
import json
import re
import zlib
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from attentional.errors import InputError
from attentional.io import atomic_path, write_text_atomic
from attentional.trace_file import (
    EVENT_KEYS,
    FORMAT,
    STEP_FLAGS,
    STEP_WINNERS,
    check_trace,
    read_trace_file,
)
from attentional.viz.palette import AGENT_RGB, ITEM_RGB, KIND_RGB, RGB, goal_rgb
from attentional.viz.tables import plural

__all__ = ["check_trace", "read_trace", "replay_html", "write_replay_html"]
from attentional.world.objects import CELL_OBJECTS, STATION_KINDS, SYMBOL_TO_KIND, ObservedClass

TRACE_FORMAT = FORMAT
"""The version of the session trace this viewer reads."""

STEP_KEYS = (*STEP_WINNERS, "energy", *STEP_FLAGS, *EVENT_KEYS)
"""Per-step arrays of shape ``(steps,)``."""

PAIR_KEYS = ("action", "position", "intended")
"""Per-step arrays of shape ``(steps, 2)``."""

GOAL_VALUE_KEYS = ("priority", "sensory_attention", "motor_attention", "boundary_attention")
"""Per-goal arrays of shape ``(steps, goals)``; a trace saved without goals lacks them."""

MOBJ_KEYS = ("mobj_cells", "mobj_predicted")
"""Per-object arrays of shape ``(steps, objects, 2)``."""

NEED_LEVELS = "need_levels"
"""The levels of the needs beside energy, ``(steps, needs)``; a one-need trace lacks it."""

_PLACEHOLDER = re.compile(r"/\*(TITLE|STYLE|SCRIPT|DATA)\*/")
"""Where the page template takes its parts."""

_QUANTA = 65535
"""16-bit fractions of an array's range for the per-goal values."""


def read_trace(path: str | Path) -> dict[str, np.ndarray]:
    """Read a session trace (``.npz`` of plain arrays), checked as the trace file is declared.

    The viewer reads the file through :mod:`attentional.trace_file`, not through
    ``sessions.trace``, which imports the agent: viz depends on the trace's arrays,
    not on who wrote them.

    Raises:
        InputError: If the file is missing, unreadable, or not a version-2 trace.
    """
    return read_trace_file(path)


def _pack(name: str, values: np.ndarray) -> tuple[dict[str, Any], bytes]:
    """One array as bytes and the header the page decodes it with.

    Series run along the last axis (time last), so that each one is contiguous.
    """
    header: dict[str, Any] = {"name": name, "shape": list(values.shape)}
    if values.dtype.kind == "f":
        low, high = float(values.min(initial=0.0)), float(values.max(initial=0.0))
        span = high - low
        scaled = np.zeros(values.shape) if span == 0 else (values - low) / span
        packed = np.rint(scaled * _QUANTA).astype("<u2")
        header.update(dtype="uint16", low=low, high=high)
        return header, packed.tobytes()
    values = values.astype(np.int64)
    if values.ndim and values.shape[-1] > 1:
        steps = np.diff(values, axis=-1)
        if steps.size == 0 or (steps.min() >= -128 and steps.max() <= 127):
            first = values[..., 0]
            packed = np.concatenate([np.zeros((*first.shape, 1), np.int64), steps], axis=-1)
            header.update(dtype="int8", delta=True, first=first.reshape(-1).tolist())
            return header, packed.astype(np.int8).tobytes()
    low, high = (int(values.min()), int(values.max())) if values.size else (0, 0)
    for dtype, name_js in (("<i1", "int8"), ("<i2", "int16"), ("<i4", "int32")):
        info = np.iinfo(dtype)
        if info.min <= low and high <= info.max:
            header["dtype"] = name_js
            return header, values.astype(dtype).tobytes()
    raise ValueError(f"{name} holds values beyond 32 bits")


def _time_last(trace: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The arrays the page reads, each with time as its last axis."""
    arrays: dict[str, np.ndarray] = {"layout_cells": trace["layout_cells"]}
    for key in STEP_KEYS:
        arrays[key] = trace[key]
    for key in PAIR_KEYS:
        arrays[key] = trace[key].T  # (2, steps)
    for key in MOBJ_KEYS:
        cells = trace[key] if key in trace else np.zeros((len(trace["energy"]), 0, 2), np.int64)
        arrays[key] = np.transpose(cells, (1, 2, 0))  # (objects, 2, steps)
    for key in GOAL_VALUE_KEYS:
        if key in trace:
            arrays[key] = trace[key].T  # (goals, steps)
    if NEED_LEVELS in trace:
        arrays[NEED_LEVELS] = trace[NEED_LEVELS].T  # (needs, steps)
    return arrays


def encode_trace(trace: dict[str, np.ndarray]) -> dict[str, Any]:
    """The trace as the page's data: a JSON-ready header and one deflated, base64 blob.

    Deterministic: the same trace gives the same text.
    """
    headers = []
    chunks = []
    offset = 0
    for name, values in _time_last(trace).items():
        header, raw = _pack(name, np.ascontiguousarray(values))
        padding = (-offset) % 8  # typed-array views need aligned offsets
        chunks.append(b"\0" * padding)
        offset += padding
        header["offset"] = offset
        header["bytes"] = len(raw)
        chunks.append(raw)
        offset += len(raw)
        headers.append(header)
    blob = zlib.compress(b"".join(chunks), 9)
    return {
        "meta": _meta(trace),
        "arrays": headers,
        "data": base64.b64encode(blob).decode("ascii"),
    }


def _meta(trace: dict[str, np.ndarray]) -> dict[str, Any]:
    """Names, shapes and colours: what the page shows besides the arrays."""
    rows, cols = trace["layout_cells"].shape
    energy = trace["energy"]
    needs = _needs(trace)
    whose = {need["station"]: need["name"] for need in needs[1:]}
    present = set(np.unique(trace["layout_cells"]).tolist())
    kinds = [
        {
            "code": int(obj.kind),
            "symbol": obj.symbol,
            "name": f"{whose[obj.symbol]}'s station" if obj.symbol in whose else obj.name,
            "rgb": KIND_RGB[obj.kind],
            "lettered": obj.is_terminal,
            # The legend names a station only where the layout has it.
            "shown": obj.kind not in STATION_KINDS or obj.kind in present,
        }
        for obj in CELL_OBJECTS
    ]
    return {
        "format": int(trace["format"]),
        "rule": str(trace.get("rule", "")),
        "layout_name": str(trace.get("layout_name", "")),
        "rows": int(rows),
        "cols": int(cols),
        "steps": len(energy),
        "goal_ids": [str(g) for g in trace["goal_ids"]],
        "goal_names": [str(g) for g in trace["goal_names"]],
        "goal_parents": [int(p) for p in trace["goal_parents"]],
        "has_goal_values": all(key in trace for key in GOAL_VALUE_KEYS),
        "mobj_ids": [int(i) for i in trace.get("mobj_ids", ())],
        "has_mobjs": "mobj_ids" in trace,
        "max_energy": needs[0]["capacity"],
        "max_energy_known": needs[0]["capacity_known"],
        "needs": needs,
        "motor_names": _motor_names(trace),
        "kinds": kinds,
        "colours": {
            "robot": AGENT_RGB,
            "item": ITEM_RGB,
            "mobj": RGB[ObservedClass.MOBJ],
            "goals": goal_rgb([int(p) for p in trace["goal_parents"]]),
        },
    }


def _needs(trace: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    """Every need the page draws a bar for: energy first, then those of ``world.needs``.

    Energy's capacity is the trace's ``max_energy``, or its highest energy when the
    trace does not say (a one-need trace); each other need's row of ``need_levels``
    is its ``level_row``.
    """
    energy = trace["energy"]
    known = "max_energy" in trace
    capacity = int(trace["max_energy"]) if known else int(max(1, energy.max(initial=1)))
    needs: list[dict[str, Any]] = [
        {"name": "energy", "station": "C", "capacity": capacity, "capacity_known": known,
         "level_row": -1, "rgb": RGB[ObservedClass.TERMINAL_C]}
    ]  # fmt: skip
    if NEED_LEVELS not in trace:
        return needs
    for row, (name, station, need_capacity) in enumerate(
        zip(trace["need_names"], trace["need_stations"], trace["need_capacities"], strict=True)
    ):
        needs.append(
            {"name": str(name), "station": str(station), "capacity": int(need_capacity),
             "capacity_known": True, "level_row": row,
             "rgb": KIND_RGB[SYMBOL_TO_KIND[str(station)]]}
        )  # fmt: skip
    return needs


def _motor_names(trace: dict[str, np.ndarray]) -> list[str]:
    """Names of the motor actions, read from the moves the robot made.

    An 8-connected world's actions are the king moves, a 4-connected one's the
    rook moves (SPEC 1.1); the trace does not say which, but every step in which
    the robot moved without a collision shows the displacement of its action.
    Empty when neither fits: the page then shows the action numbers.
    """
    from attentional.world.grid import MOVE_NAMES, moves

    motor = trace["action"][:-1, 0]
    clean = (
        (trace["moved"][:-1] > 0)
        & (trace["collisions_mobj"][:-1] == 0)
        & (trace["collisions_sobj"][:-1] == 0)
    )
    displacement = np.diff(trace["position"], axis=0)[clean]
    for connectivity in (8, 4):
        table = np.array(moves(connectivity))
        if trace["action"][:, 0].min() < 0 or trace["action"][:, 0].max() >= len(table):
            continue
        if np.array_equal(table[motor[clean]], displacement):
            return list(MOVE_NAMES[connectivity])
    return []


def _asset(name: str) -> str:
    return resources.files("attentional.viz").joinpath("assets", name).read_text("utf-8")


def replay_html(trace: dict[str, np.ndarray], title: str | None = None) -> str:
    """The replay page of ``trace`` (checked first), as one HTML document.

    Raises:
        InputError: If the trace is not a consistent version-2 trace.
    """
    check_trace(trace)
    payload = encode_trace(trace)
    if title is None:
        meta = payload["meta"]
        title = f"replay: {meta['layout_name'] or 'layout'}, {plural(meta['steps'], 'step')}"
    # "<" escaped so that no goal name can close the script element.
    data = json.dumps(payload, separators=(",", ":")).replace("<", "\\u003c")
    parts = {
        "TITLE": _escape(title),
        "STYLE": _asset("replay.css"),
        "SCRIPT": _asset("replay.js"),
        "DATA": data,
    }
    # One pass, so that nothing inserted is read again as a placeholder.
    return _PLACEHOLDER.sub(lambda match: parts[match.group(1)], _asset("replay.html"))


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def write_replay_html(trace: dict[str, np.ndarray], path: str | Path) -> None:
    """Write the replay page of ``trace`` to ``path`` atomically."""
    write_text_atomic(path, replay_html(trace))


CHROMIUM_ARGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)
"""How the viewer's own tools start a system Chromium: headless, offline, quiet."""


def find_chromium() -> str | None:
    """The system Chromium (Debian's package), or None."""
    import shutil

    for name in ("/usr/bin/chromium", "chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    return None


def screenshot(page: str | Path, path: str | Path, step: int = 0, width: int = 1400) -> None:
    """A PNG of the replay page ``page`` showing ``step``, taken with headless Chromium.

    Raises:
        InputError: If Playwright or Chromium is missing, or the page does not start.
    """
    try:
        from playwright.sync_api import Error, sync_playwright
    except ImportError:
        raise InputError("--screenshot", "needs Playwright: pip install -e '.[viewer]'") from None
    chromium = find_chromium()
    if chromium is None:
        raise InputError("--screenshot", "needs Chromium (apt-get install -y chromium)")
    url = f"{Path(page).resolve().as_uri()}#step={step}"
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
            try:
                view = browser.new_page(viewport={"width": width, "height": 900})
                view.goto(url)
                view.wait_for_selector("#viewer[data-ready='true']", timeout=60_000)
                with atomic_path(path, suffix=".png") as tmp:
                    view.screenshot(path=str(tmp), full_page=True)
            finally:
                browser.close()
    except Error as error:
        raise InputError(page, f"the page did not start: {error.message.splitlines()[0]}") from None
