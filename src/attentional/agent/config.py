"""The agent's settings: every [ours] choice of SPEC section 3, with its default."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    ValidationError,
    field_validator,
    model_serializer,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from attentional.errors import known_names
from attentional.learning.config import MAX_MOBJ_HORIZON, ONE_STEP_HORIZON
from attentional.learning.policy import TIE_TOLERANCE
from attentional.learning.states import DEFAULT_ATTENTION_RANGE, MAX_ATTENTION_RANGE
from attentional.world.config import MAX_NEEDS, WorldConfig

FmLearning = Literal["attention", "random", "uniform", "far", "novelty", "everything", "none"]
"""What the forward models learn from (SPEC 3.5): see :attr:`AgentConfig.fm_learning`; each
mode is a function of :mod:`attentional.agent.fm_learning`."""
FmRate = Literal["associability", "fixed"]
"""How fast a forward model adapts (SPEC 3.5): see :attr:`AgentConfig.fm_rate`."""
AvoidTies = Literal["guided", "random"]
"""How ties in an avoid goal's map are broken (SPEC 3.4): see :attr:`AgentConfig.avoid_ties`."""
MoveFilter = Literal["all", "goto", "none"]
"""Motor leaves that use the Move primitive's prediction filter: :attr:`AgentConfig.move_filter`."""

NeedName = Annotated[str, Field(pattern=r"^[a-z][a-z0-9_]{0,15}$")]
"""A need's name: ``energy``, or the name of one of ``world.needs``."""

_REMOVED = {
    "background_weight": (
        "was removed: forward-model learning is chosen by agent.fm_learning and its rate by"
        " agent.fm_rate (SPEC 3.5)"
    ),
}


class AgentConfig(BaseModel):
    """Settings of the Attentional Agent (SPEC 3). Defaults are SPEC.md's.

    Every number has a finite range; NaN and infinities are refused. Types are
    strict: ``commitment = "yes"`` or ``attention_range = 3.0`` are refused, not
    converted.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    attention_range: int = Field(
        DEFAULT_ATTENTION_RANGE,
        ge=1,
        le=MAX_ATTENTION_RANGE,
        description=(
            "R: objects closer than R cells are in range, 1 .. 10; the avoid_minus and"
            " avoid_mobj maps must be built for the same R (training.attention_range)"
            " [paper: R = 3]."
        ),
    )
    avoid_mobj_horizon: int = Field(
        ONE_STEP_HORIZON,
        ge=ONE_STEP_HORIZON,
        le=MAX_MOBJ_HORIZON,
        description=(
            "Steps the Avoid MObj leaf's map looks ahead, 1 .. 8; its avoid_mobj maps must be"
            " trained for the same (training.avoid_mobj_horizon). 1 (default): SPEC 2's"
            " one-step map read at the nearest MObj in range [paper, read literally]; k >= 2:"
            " the k-step map, its values added over every MObj in range [ours]."
        ),
    )
    decay: float = Field(
        0.5, ge=0.0, lt=1.0, description="S-AI and M-AI decay factor per step [ours]."
    )
    decay_floor: float = Field(
        0.05, ge=0.0, le=1.0, description="A decayed index below this is 0 [ours]."
    )
    tie_tolerance: float = Field(
        TIE_TOLERANCE,
        ge=0.0,
        le=1.0,
        description="Actions within this of a map's best value tie [ours].",
    )
    commitment: bool = Field(
        True,
        description="A switch to Power Monitor suspends Transport until docked and full [ours].",
    )
    avoid_ties: AvoidTies = Field(
        "guided",
        description=(
            "Ties in an avoid goal's map (flat away from the hazard): 'guided' (default)"
            " breaks them by the map of the motor goal that would win without the avoid"
            " goals, then at random [ours]; 'random': the avoid goal's own map alone, ties"
            " at random [paper, read literally: the action is selected in the scope of the"
            " active goal]."
        ),
    )
    move_filter: MoveFilter = Field(
        "all",
        description=(
            "Motor leaves that refuse a move into a cell predicted occupied by a moving object"
            " at t+1, or a predicted swap: 'all' (default) [ours], 'goto' (only the Goto"
            " leaves, whose Route-Planning the paper's Fig. 1 shows) [paper], or 'none'. The"
            " avoid leaves refuse SObj, border and Obj- cells in every case."
        ),
    )
    switch_min_boundary: float = Field(
        0.05,
        ge=0.0,
        le=1.0,
        description="A switch to Power Monitor needs its B-AI above this [ours].",
    )
    fm_learning: FmLearning = Field(
        "attention",
        description=(
            "What the forward models learn (SPEC 3.5). 'attention' (default): the transitions"
            " of the objects in range, closer than R [paper: learning where attention is];"
            " 'random': as many transitions per step as 'attention' would learn, drawn from the"
            " agent's generator among the objects in sensor range; 'uniform': attention's"
            " budget of the session so far, every transition in sensor range learned with the"
            " same chance at every step; 'far': the same, of the objects out of range only;"
            " 'novelty': every transition in sensor range whose novelty n_o (the S-AI's input)"
            " is above fm_novelty_threshold; 'everything': every transition in sensor range;"
            " 'none': constant velocity forever [ours, controls]."
        ),
    )
    fm_novelty_threshold: float = Field(
        0.0,
        ge=0.0,
        lt=1.0,
        description=(
            "fm_learning = 'novelty' learns a transition whose novelty n_o = min(1, error / 2)"
            " is above this, 0 <= threshold < 1; n_o is 0, 0.5 or 1, so below 0.5 every wrong"
            " prediction is learned, from 0.5 only those 2 cells off or more [ours]."
        ),
    )
    fm_rate: FmRate = Field(
        "associability",
        description=(
            "Rate at which a known key adapts (SPEC 3.5). 'associability' (default): per key,"
            " alpha <- g * n + (1 - g) * alpha, then eta = eta_min + (1 - eta_min) * alpha"
            " [ours, after Pearce & Hall 1980]; 'fixed': eta = fm_fixed_rate [ours]."
        ),
    )
    fm_associability_gain: float = Field(
        0.3,
        ge=0.0,
        le=1.0,
        description="g: weight of the latest novelty in a key's associability, per visit [ours].",
    )
    fm_min_rate: float = Field(
        0.05,
        ge=0.0,
        le=1.0,
        description="eta_min: the adaptation rate of a key whose associability is 0 [ours].",
    )
    fm_fixed_rate: float = Field(
        0.2,
        ge=0.0,
        le=1.0,
        description="eta of fm_rate = 'fixed', per learned transition [ours].",
    )
    collect_retry_steps: int = Field(
        50,
        ge=0,
        le=1_000_000,
        description=(
            "Steps a Collect Obj+ goal that failed (its M-AI decayed to 0 before it reached"
            " the Obj+) leaves that Obj+ alone [ours]."
        ),
    )
    rule: str = Field(
        "attention",
        pattern=r"^[A-Za-z_][A-Za-z0-9_]*$",
        description=(
            "The arbitration rule that picks who acts (SPEC 5): 'attention' (default, the"
            " paper's competition of SPEC 3.4), 'priority', 'top_q', 'greatest_mass',"
            " 'greatest_mass_norm', 'negotiated_w', or any rule registered in"
            " attentional.arbitration.RULES [ours]."
        ),
    )
    priority_low_energy: float = Field(
        0.58,
        ge=0.0,
        le=1.0,
        description=(
            "A share of each need's capacity (world.max_energy for the energy), 0 to 1: the"
            " 'priority' rule hands the motor to a homeostatic goal when its level is below"
            " this share, and keeps it there until docked and full (SPEC 5; default 0.58,"
            " 580 of 1000, where the attention agent's Power Monitor overtakes Transport,"
            " SPEC 3.4), so that the rule means the same in every world [ours]."
        ),
    )
    priority_low_needs: tuple[Annotated[float, Field(ge=0.0, le=1.0)], ...] = Field(
        (),
        max_length=MAX_NEEDS - 1,
        description=(
            "The 'priority' rule's thresholds of the needs beside energy, in world.needs"
            " order: each a share of its need's capacity, 0 to 1, below which the need's"
            " monitor takes the motor until it is full on its station (empty: every need"
            " takes priority_low_energy's share) [ours]."
        ),
    )
    priority_order: tuple[NeedName, ...] = Field(
        (),
        max_length=MAX_NEEDS,
        description=(
            "The needs' names (energy and those of world.needs) in the order the"
            " 'priority' rule serves them when several are low; unlisted ones follow in"
            " the default order (empty: energy, then world.needs in order) [ours]."
        ),
    )
    forward_model_pretrain_steps: int = Field(
        0,
        ge=0,
        le=1_000_000,
        description=(
            "Steps of watching every MObj from outside the sensors before the session, each"
            " transition learned by the same rule [ours: the robot could not see that]."
        ),
    )

    @field_validator("priority_low_energy", mode="before")
    @classmethod
    def _a_share(cls, value: Any) -> Any:
        """A threshold in energy units (580) is refused with its share (0.58 of 1000)."""
        if type(value) in (int, float) and value > 1:
            raise PydanticCustomError(
                "energy_units",
                f"is now a share of the need's capacity, 0 to 1 ({value:g} energy units of"
                f" the default world.max_energy, 1000, is {value / 1000:g})",
            )
        return value

    @field_validator("priority_order")
    @classmethod
    def _each_once(cls, names: tuple[str, ...]) -> tuple[str, ...]:
        twice = next((name for i, name in enumerate(names) if name in names[:i]), None)
        if twice is not None:
            raise ValueError(f"{twice!r} is listed twice (each need once)")
        return names

    @model_serializer(mode="wrap")
    def _dump(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """Its fields, less ``avoid_mobj_horizon`` at 1 and the needs' priority settings when empty.

        Fingerprints and written configs hash or hold this dump: runs at the
        default keep the ones they had before the options existed.
        """
        dumped: dict[str, Any] = handler(self)
        if dumped.get("avoid_mobj_horizon") == ONE_STEP_HORIZON:
            del dumped["avoid_mobj_horizon"]
        for name in ("priority_low_needs", "priority_order"):
            if not dumped.get(name, True):
                del dumped[name]
        return dumped

    def priority_fault(self, world: WorldConfig) -> tuple[str, str] | None:
        """What is wrong with the 'priority' rule's need settings in ``world``, or None.

        ``priority_low_needs`` holds one share per need of ``world.needs`` (or none);
        ``priority_order`` names needs of the world only (energy and ``world.needs``).

        Returns:
            The field and what is wrong with it, in a few words.
        """
        shares, needs = self.priority_low_needs, world.needs
        if shares and len(shares) != len(needs):
            held = f"{len(shares)} share" + ("s" if len(shares) != 1 else "")
            named = f"{len(needs)} need" + ("s" if len(needs) != 1 else "")
            return (
                "priority_low_needs",
                f"holds {held}, and world.needs has {named} (give one share per need, in its"
                " order, or none)",
            )
        names = world.need_names
        for name in self.priority_order:
            if name not in names:
                return (
                    "priority_order",
                    f"{name!r} is no need of the world{known_names(name, list(names), 'needs')}",
                )
        return None

    def priority_shares(self, world: WorldConfig) -> dict[str, float]:
        """Each need's threshold share of its capacity for the 'priority' rule, by name."""
        shares = self.priority_low_needs or (self.priority_low_energy,) * len(world.needs)
        return dict(zip(world.need_names, (self.priority_low_energy, *shares), strict=True))

    def priority_rank(self, world: WorldConfig) -> dict[str, int]:
        """Each need's place in the 'priority' rule's order (lower is served first), by name."""
        listed = [name for name in self.priority_order if name in world.need_names]
        order = [*listed, *(name for name in world.need_names if name not in listed)]
        return {name: rank for rank, name in enumerate(order)}

    @model_validator(mode="before")
    @classmethod
    def _refuse_removed(cls, data: Any) -> Any:
        """A removed setting is refused with what replaced it, at its own name."""
        if isinstance(data, dict):
            errors = [
                InitErrorDetails(
                    type=PydanticCustomError("removed_setting", hint),
                    loc=(name,),
                    input=data[name],
                )
                for name, hint in _REMOVED.items()
                if name in data
            ]
            if errors:
                raise ValidationError.from_exception_data(cls.__name__, errors)
        return data
