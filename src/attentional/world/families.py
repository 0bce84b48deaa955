"""World families: each a generator of worlds from a seed, and the settings they share (SPEC 1.6.1).

A family is one function, ``seed -> Layout`` (a checked layout named
``generated:NAME:SEED``; same seed, same bytes), and its registration
(:func:`register_family`) with a hypothesis (what the family is built to show) and
the config settings every world of it shares (:attr:`Family.overrides`).
``generated:NAME:S`` then names its layout wherever a layout is named, and
``experiment.layout = "generated:NAME:seed"`` runs simulation i on
``generated:NAME:(seed + i)``. A family of one's own::

    from attentional.world.families import Family, drawn_layout, register_family
    from attentional.world.family_layouts import traffic_cells
    from attentional.world.layout import Layout

    def busy_layout(seed: int) -> Layout:
        return drawn_layout("busy", seed, traffic_cells)

    busy = {"world.moving_count_min": 30, "world.moving_count_max": 40}
    register_family(Family("busy", "What it shows.", busy_layout, busy))

The shipped families (their layouts' rules in :mod:`attentional.world.family_layouts`):
``needs-1`` to ``needs-4`` (energy and up to three more needs, their stations spread
out), ``traffic`` (60-120 moving objects changing routes) and ``far-station`` (C
off the A-B route, a battery short of a delivery). Each draws a 30 x 50 layout in about 20 ms
(``benchmarks/families.py``, seeds 0-99: 13 to 25 ms on average by family, 90 ms at
the most), redraws and the layout's check included.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import tomli_w
from pydantic import ValidationError

from attentional.errors import InputError, known_names, quoted
from attentional.inputs import for_strict_validation
from attentional.world.config import WorldConfig
from attentional.world.family_layouts import (
    FAR_DETOUR,
    FAR_ENERGY,
    FAR_LEG,
    FAR_SHARE,
    STATION_GAP,
    drawn_layout,
    family_layout_name,
    far_station_cells,
    needs_cells,
    traffic_cells,
)
from attentional.world.layout import FAMILY_NAME, Layout, use_families

__all__ = [
    "FAMILIES",
    "Family",
    "drawn_layout",
    "family",
    "family_config_text",
    "family_layout_name",
    "family_overrides",
    "register_family",
]

_NAME = re.compile(rf"^{FAMILY_NAME}$")
_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")
_DOTTED = re.compile(r"^[a-z_]+\.[a-z_0-9]+$")
RESERVED = "seed"
"""Not a family's name: ``generated:seed`` is a layout per simulation already."""


@dataclass(frozen=True)
class Family:
    """A family of worlds: a generator of layouts from a seed, and the settings they share.

    Attributes:
        name: Lower-case words joined by hyphens (``far-station``), not ``seed``;
            ``generated:NAME:SEED`` names its layouts.
        hypothesis: One paragraph: what the family is built to show, which rule should
            win and why.
        layout: ``layout(seed)``, for a seed of 0 to 2^63 - 1: the checked layout named
            ``generated:NAME:SEED``, the same bytes for the same seed.
        overrides: The config fields every world of the family sets,
            ``{"section.field": value}``, each value as TOML reads it (numbers,
            strings, booleans, arrays as tuples, tables as dicts): a sweep case's
            fields as they are (``dict(overrides)``), ``--set`` strings by
            :func:`family_overrides`. Kept read-only; the ``world.*`` ones are checked
            here (:meth:`world`).
    """

    name: str
    hypothesis: str
    layout: Callable[[int], Layout]
    overrides: Mapping[str, Any]

    def __post_init__(self) -> None:
        if not _NAME.match(self.name) or self.name == RESERVED or len(self.name) > 40:
            raise ValueError(
                f"a family's name is lower-case words of letters and digits joined by"
                f" hyphens, at most 40 characters, not {RESERVED!r}: not {self.name!r}"
            )
        for key, value in self.overrides.items():
            if not _DOTTED.match(key):
                raise ValueError(f"family {self.name}: {key!r} is not section.field")
            toml_value(value)  # refuses what TOML cannot write
        object.__setattr__(self, "overrides", MappingProxyType(dict(self.overrides)))
        try:
            self.world()
        except ValidationError as error:
            fault = error.errors()[0]
            where = ".".join(str(part) for part in ("world", *fault["loc"]))
            raise ValueError(f"family {self.name}: {where}: {fault['msg']}") from None

    def world(self) -> WorldConfig:
        """The world settings of its worlds: its ``world.*`` overrides over the defaults.

        They are checked when the family is made; the other sections' are checked where a
        config reads them.
        """
        fields = {
            key.split(".")[1]: value
            for key, value in self.overrides.items()
            if key.startswith("world.")
        }
        return WorldConfig.model_validate(for_strict_validation(fields), strict=True)


FAMILIES: dict[str, Family] = {}
"""Every registered family by name, in the order registered."""


def register_family(family: Family) -> Family:
    """Make ``family`` known by its name (again under the same name: replaced)."""
    FAMILIES[family.name] = family
    return family


def family(name: str, where: str = "family") -> Family:
    """The family called ``name``.

    Raises:
        InputError: ``WHERE: unknown family 'NAME' (did you mean ...? families: ...)``.
    """
    if name not in FAMILIES:
        listed = known_names(name, FAMILIES, "families")
        raise InputError(where, f"unknown family {quoted(name)}{listed}")
    return FAMILIES[name]


def family_overrides(name: str) -> list[str]:
    """Family ``name``'s overrides as ``section.key=VALUE`` strings, VALUE in TOML (``--set``).

    Raises:
        InputError: For an unknown family.
    """
    return [f"{key}={toml_value(value)}" for key, value in family(name).overrides.items()]


def toml_value(value: Any) -> str:
    """``value`` written as one line of TOML: a number, string, boolean, array or inline table.

    Raises:
        ValueError: For anything else, or a number that is not finite.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{value} is not a finite number")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string, escapes and all
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(item) for item in value) + "]"
    if isinstance(value, Mapping):
        pairs = (
            f"{key if _BARE_KEY.match(key) else json.dumps(key)} = {toml_value(item)}"
            for key, item in value.items()
        )
        return "{" + ", ".join(pairs) + "}"
    raise ValueError(f"{type(value).__name__} {quoted(value)} is not a TOML value")


def family_config_text(family: Family, layout_ref: str, header: str = "") -> str:
    """A config file of the family's overrides with ``experiment.layout = layout_ref``.

    Args:
        family: The family.
        layout_ref: The layout its ``experiment.layout`` names (a file, as the config's
            reader sees it: relative to the working directory).
        header: Comment lines first (each starting with ``#``).
    """
    document: dict[str, dict[str, Any]] = {"experiment": {"layout": layout_ref}}
    for key, value in family.overrides.items():
        section, name = key.split(".")
        document.setdefault(section, {})[name] = value
    return header + tomli_w.dumps(document)


def _member(name: str, seed: int) -> Layout:
    """``generated:NAME:SEED``: family ``name``'s layout of ``seed``, its name checked."""
    label = family_layout_name(name, seed)
    layout = family(name, label).layout(seed)
    if layout.name != label:
        raise InputError(label, f"family {name}'s layout of seed {seed} is named {layout.name}")
    return layout


use_families(_member)


# The shipped families.

NEEDS: tuple[dict[str, Any], ...] = (
    {
        "name": "water",
        "station": "W",
        "capacity": 300,
        "step_cost": 1,
        "move_cost": 0,
        "restore_rate": 100,
        "reward": 10.0,
    },
    {
        "name": "food",
        "station": "F",
        "capacity": 700,
        "step_cost": 1,
        "move_cost": 1,
        "restore_rate": 100,
        "reward": 10.0,
    },
    {
        "name": "health",
        "station": "H",
        "capacity": 500,
        "step_cost": 0,
        "move_cost": 1,
        "restore_rate": 100,
        "reward": 10.0,
    },
)
"""The needs beside energy of ``needs-2`` to ``needs-4``, in that order: each drains another
way (water with time, food with time and twice with moves, health with moves only)."""

_DRAINS = {
    "water": "water with time",
    "food": "food with time and twice as fast moving",
    "health": "health with moves",
}

NEEDS_ENERGY = {"world.max_energy": 1000, "world.move_cost": 1, "world.idle_cost": 0}
"""Energy in the needs families: the paper's battery, a unit per move, nothing to stay."""


def _needs_family(count: int) -> Family:
    name = f"needs-{count}"

    def layout(seed: int) -> Layout:
        return drawn_layout(name, seed, lambda rng: needs_cells(rng, count))

    if count == 1:
        hypothesis = (
            "One need, energy, its station C placed as the stations of needs-2 to needs-4 are"
            " (off the A-B corridor, anew on every seed): the paper's one-need world on"
            " layouts drawn the same way, the reference of the series. The rules should rank"
            " here as they do on generated layouts; what changes from needs-1 to needs-4 is"
            " the needs' doing."
        )
    else:
        needs = NEEDS[: count - 1]
        names = ["energy (C)", *(f"{need['name']} ({need['station']})" for need in needs)]
        drains = ["energy with moves", *(_DRAINS[need["name"]] for need in needs)]
        capacities = [NEEDS_ENERGY["world.max_energy"], *(need["capacity"] for need in needs)]
        hypothesis = (
            f"{count} needs, {', '.join(names[:-1])} and {names[-1]}, each station off the"
            f" A-B corridor and {STATION_GAP} moves or more from the others, placed anew on"
            f" every seed. The needs drain in different ways ({', '.join(drains)}) from"
            f" capacities of {min(capacities)} to {max(capacities)}, so which one runs out"
            " first depends on how the robot spends its steps (moving, waiting for a moving"
            " object, docked at another station), and what serving it costs depends on where"
            " its station lies, which changes from seed to seed (the station nearest B is not"
            " the same need on every seed). No fixed order of visits is best on every layout:"
            " a rule that serves the needs in a fixed order at fixed thresholds (priority)"
            " should lose to one that weighs each need's urgency against its value map from"
            " where the robot is, and the gap should grow with the number of needs."
        )
    overrides = {**NEEDS_ENERGY, "world.needs": NEEDS[: count - 1]}
    return Family(name, hypothesis, layout, overrides)


def _traffic_layout(seed: int) -> Layout:
    return drawn_layout("traffic", seed, traffic_cells)


TRAFFIC = Family(
    "traffic",
    "60 to 120 moving objects on a generated layout, 80% of them across the corridors"
    " A-B, B-C and C-A, 30% erratic (pausing with probability 0.2 a step) and the others"
    " changing route 3 times in a session. The next cell of an object is then often not"
    " the one a one-step prediction gives, and a robot that only refuses the move onto an"
    " object's predicted next cell (the Move primitive's filter; the one-step avoid_mobj"
    " map, which repeats it) walks into places it cannot leave. The k-step avoid map"
    " (training.avoid_mobj_horizon = 3) should collide less than the one-step one, and"
    " leaving Collision-Avoidance out (experiment.without_goals) should cost more"
    " collisions here than with the paper's 5-15 objects. Rules that let an avoid goal"
    " take the motor (attention, priority) should collide less than those that compare"
    " or sum raw values (top_q, greatest_mass), where an avoid goal's values rarely win.",
    _traffic_layout,
    {
        "world.moving_count_min": 60,
        "world.moving_count_max": 120,
        "world.corridor_fraction": 0.8,
        "world.erratic_fraction": 0.3,
        "world.p_pause": 0.2,
        "world.max_observed_mobjs": 120,
        "experiment.route_changes": 3,
    },
)


def _far_station_layout(seed: int) -> Layout:
    return drawn_layout("far-station", seed, far_station_cells)


FAR_STATION = Family(
    "far-station",
    f"C off the A-B route (going by it costs {FAR_DETOUR} moves or more) and a battery of"
    f" {FAR_ENERGY} moves, at most {FAR_SHARE} of the cycle A->B->C->A, with Obj+ (10 energy"
    " each) both on the route and off it: no delivery fits between two visits to C, so the"
    " robot recharges on every transport, at C while carrying or from the Obj+. Every leg"
    f" from C to a cell of the route and back takes at most {FAR_LEG} of the battery, so"
    " the task can be done with a margin for detours, dodges and a late turn; the energy"
    " the robot needs to reach C runs from none near C to a third of the battery at the"
    " route's far end. A switch on energy alone is then wrong somewhere: priority's"
    " threshold (agent.priority_low_energy, a share of the battery) is too high where C"
    " or an Obj+ is near (it turns back early) and, lowered, too low where C is far, and"
    " attention's Power Monitor reads energy alone too (its B-AI). The rules that weigh"
    " Power Monitor's value map, which falls with the distance to C, against Transport's"
    " (top_q, greatest_mass, negotiated_w) can switch where the robot is, and should"
    " deplete less; a threshold tuned on one block of layouts should not carry over to"
    " the next. joint's energy bins (50 units) are about half this battery: it sees"
    " little of the energy here.",
    _far_station_layout,
    {"world.max_energy": FAR_ENERGY, "world.connectivity": 8},
)


for _family in (*(_needs_family(count) for count in range(1, 5)), TRAFFIC, FAR_STATION):
    register_family(_family)
