"""The world's settings: every [ours] choice of SPEC section 1, with its default.

Every number has a finite range (``ge``/``le`` below), NaN and infinity are refused,
and types are strict: ``"yes"`` is not a bool, ``"10"`` or ``10.0`` not an int.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    field_validator,
    model_serializer,
    model_validator,
)

MAX_ENERGY = 100_000
"""The largest battery (and energy cost or charge per step): 100 times the paper's."""
MAX_STEPS = 1_000_000
"""The longest session, and the longest Obj+ regeneration, steps."""
MAX_MOVING_OBJECTS = 200
"""The most moving objects of one world, listed or generated."""
MAX_NEEDS = 4
"""The most homeostatic variables of one world: energy and up to three more."""
STATION_SYMBOLS = ("W", "F", "H")
"""The station symbols of the needs other than energy (C is energy's)."""
NEED_NAME_PATTERN = r"^[a-z][a-z0-9_]{0,15}$"
"""A need's name: lower case, up to 16 characters (``energy`` is the first need's)."""


class NeedConfig(BaseModel):
    """A homeostatic variable other than energy (SPEC 1.8): its capacity, costs and station.

    Its level starts full, falls by ``step_cost`` every step and ``move_cost`` more on a
    step with a move, rises by ``restore_rate`` on each step that starts and ends on
    its station, and its reaching 0 ends the session, as energy's does.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    name: str = Field(
        pattern=NEED_NAME_PATTERN,
        description="Its name (lower case, up to 16 characters; not energy) [ours].",
    )
    station: Literal["W", "F", "H"] = Field(
        description="Its station's symbol in the layout: W, F or H, one cell [ours]."
    )
    capacity: int = Field(
        600, gt=0, le=MAX_ENERGY, description="Its largest level, 1 .. 100000 [ours]."
    )
    step_cost: int = Field(1, ge=0, le=MAX_ENERGY, description="Level lost every step [ours].")
    move_cost: int = Field(
        0, ge=0, le=MAX_ENERGY, description="Level lost more on a step with a move [ours]."
    )
    restore_rate: int = Field(
        100, gt=0, le=MAX_ENERGY, description="Level added per step on its station [ours]."
    )
    reward: float = Field(
        10.0,
        ge=-1000.0,
        le=1000.0,
        description="Reward of the first restoring step of a stay on its station [ours].",
    )

    @field_validator("name")
    @classmethod
    def _not_energy(cls, value: str) -> str:
        if value == "energy":
            raise ValueError("energy is the first need already (world.max_energy and its costs)")
        return value


class WorldConfig(BaseModel):
    """Settings of the GridWorld (SPEC 1). Defaults are SPEC.md's."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    connectivity: Literal[4, 8] = Field(
        8,
        description=(
            "8: king moves, Chebyshev distance; 4: rook moves, Manhattan; the integer 4 or 8"
            " [ours]."
        ),
    )
    max_energy: int = Field(
        1000,
        gt=0,
        le=MAX_ENERGY,
        description=(
            "Battery capacity, energy units, 1 .. 100000 (the energy map has a state per unit)"
            " [paper]."
        ),
    )
    move_cost: int = Field(
        1,
        ge=0,
        le=MAX_ENERGY,
        description="Energy per motor action other than STAY, blocked or not, 0 .. 100000 [paper].",
    )
    idle_cost: int = Field(
        0, ge=0, le=MAX_ENERGY, description="Energy per STAY, 0 .. 100000 [ours]."
    )
    charge_rate: int = Field(
        100,
        gt=0,
        le=MAX_ENERGY,
        description="Energy added per step docked on C (start and end on C), 1 .. 100000 [ours].",
    )
    plus_regen_steps: int = Field(
        100,
        ge=0,
        le=MAX_STEPS,
        description="Steps an Obj+ stays empty after it is collected, 0 .. 10^6 [ours].",
    )
    p_pause: float = Field(
        0.05, ge=0.0, le=1.0, description="Per-step pause probability of an erratic MObj [ours]."
    )
    transport_commands: int = Field(
        10,
        gt=0,
        le=10_000,
        description="Deliveries that end a session successfully, 1 .. 10000 [paper].",
    )
    max_steps: int = Field(
        5000,
        gt=0,
        le=MAX_STEPS,
        description="Steps after which a session is truncated, 1 .. 10^6 [ours].",
    )
    sensor_range: int = Field(
        5, ge=1, le=20, description="Half-width of the observation window, cells [ours]."
    )
    max_observed_mobjs: int = Field(
        32,
        ge=1,
        le=1000,
        description="Slots for MObjs in the observation (fixed size, masked), 1 .. 1000 [ours].",
    )
    moving_count_min: int = Field(
        5,
        ge=0,
        le=MAX_MOVING_OBJECTS,
        description="Fewest generated MObjs, 0 .. 200 [paper: 5-15].",
    )
    moving_count_max: int = Field(
        15,
        ge=0,
        le=MAX_MOVING_OBJECTS,
        description="Most generated MObjs, 0 .. 200 [paper: 5-15].",
    )
    erratic_fraction: float = Field(
        0.2, ge=0.0, le=1.0, description="Share of generated MObjs that are erratic [ours]."
    )
    corridor_fraction: float = Field(
        0.8,
        ge=0.0,
        le=1.0,
        description="Share of generated MObjs placed across an A-B, B-C or C-A corridor [ours].",
    )
    needs: tuple[NeedConfig, ...] = Field(
        (),
        max_length=MAX_NEEDS - 1,
        description=(
            "The needs beside energy, up to 3, each with its station (W, F or H) in the layout"
            " [ours]."
        ),
    )
    charge_reward_needs_charge: bool = Field(
        True,
        description=(
            "Docking on C earns its +10 only when it adds energy (no reward for a full"
            " battery) [ours]."
        ),
    )

    @field_validator("connectivity", mode="before")
    @classmethod
    def _integer_connectivity(cls, value: object) -> object:
        # A literal matches by equality, so 8.0 (and True for 1) would pass as 8: only an int.
        if type(value) is not int:
            kind = type(value).__name__
            raise ValueError(f"must be the integer 4 or 8, not {kind} {value!r:.40}")
        return value

    @model_serializer(mode="wrap")
    def _without_empty_needs(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        # A world with energy alone is written as it was before needs existed (same bytes
        # in its config, provenance and records' fingerprints).
        data: dict[str, Any] = handler(self)
        if not self.needs:
            data.pop("needs", None)
        return data

    @property
    def need_names(self) -> tuple[str, ...]:
        """Every need's name, energy first."""
        return ("energy", *(need.name for need in self.needs))

    @property
    def capacities(self) -> tuple[int, ...]:
        """Every need's capacity, energy's (``max_energy``) first."""
        return (self.max_energy, *(need.capacity for need in self.needs))

    @model_validator(mode="after")
    def _check_needs(self) -> WorldConfig:
        names = [need.name for need in self.needs]
        stations = [need.station for need in self.needs]
        for values, what in ((names, "name"), (stations, "station")):
            twice = next((v for i, v in enumerate(values) if v in values[:i]), None)
            if twice is not None:
                raise ValueError(f"two needs have the {what} {twice!r}")
        return self

    @model_validator(mode="after")
    def _check_count_range(self) -> WorldConfig:
        if self.moving_count_min > self.moving_count_max:
            raise ValueError(
                f"moving_count_min ({self.moving_count_min}) is above moving_count_max"
                f" ({self.moving_count_max})"
            )
        return self
