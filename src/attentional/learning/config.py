"""Settings of value-map training: every [paper] and [ours] choice of SPEC 2, with its default.

Every number has a finite documented range (NaN and infinity are refused)
and types are strict: ``iterations = true`` or ``"2"`` is refused, not
converted (an integer is accepted for a float field).

The world's own numbers (rewards, energy per Obj+/Obj-, the battery size,
the move cost, connectivity) are not repeated here: the sub-problems read
them from :mod:`attentional.world.objects` and
:class:`~attentional.world.config.WorldConfig`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    Strict,
    field_validator,
    model_serializer,
    model_validator,
)

from attentional.inputs import distinct
from attentional.learning.policy import TIE_TOLERANCE
from attentional.learning.states import DEFAULT_ATTENTION_RANGE, MAX_ATTENTION_RANGE

IterationUnit = Literal["update", "episode"]

MAX_ITERATIONS = 1_000_000_000
"""The most training iterations of a run: a thousand times the paper's million, far from
the 64-bit counters of the kernel."""
MAX_SNAPSHOTS = 100
"""The most snapshot counts of a run (each is a copy of the Q table)."""
MAX_EPISODE_CAP = 1_000_000
"""The longest episode of any sub-problem, steps."""
ONE_STEP_HORIZON = 1
"""``avoid_mobj_horizon`` of SPEC 2's one-step ``avoid_mobj`` map (the default)."""
MAX_MOBJ_HORIZON = 8
"""The longest look-ahead of a k-step ``avoid_mobj`` map, steps."""


class TrainingConfig(BaseModel):
    """How value maps are learned and judged (SPEC 2). Defaults are SPEC.md's."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    alpha: float = Field(
        0.1, gt=0.0, le=1.0, description="Q-learning step size, in (0, 1] [paper]."
    )
    gamma: float = Field(0.9, ge=0.0, lt=1.0, description="Discount factor, in [0, 1) [paper].")
    epsilon: float = Field(
        0.1,
        ge=0.0,
        le=1.0,
        description="Probability of a uniformly random action (epsilon-greedy), 0 .. 1 [ours].",
    )
    tie_tolerance: float = Field(
        TIE_TOLERANCE,
        ge=0.0,
        le=1.0,
        description=(
            "Actions whose value is within this of the best tie, 0 .. 1; greedy choices break"
            " ties uniformly at random from the seeded generator [ours]."
        ),
    )
    iteration_unit: IterationUnit = Field(
        "update",
        description=(
            "What one training iteration is: one Q update, or one episode [ours; the paper"
            " says 'training sessions' and 'iterations']."
        ),
    )
    iterations: int = Field(
        1_000_000,
        gt=0,
        le=MAX_ITERATIONS,
        description="Iterations of a full training run, 1 .. 10^9 [paper: a million].",
    )
    snapshots: tuple[Annotated[int, Strict(), Field(gt=0, le=MAX_ITERATIONS)], ...] = Field(
        (250_000, 500_000, 750_000),
        max_length=MAX_SNAPSHOTS,
        strict=False,  # a TOML array is a list: the items themselves are strict
        description=(
            "Iteration counts at which the map is also saved, each 1 .. 10^9, at most 100"
            " [paper, Fig. 3]; the final count is always a snapshot."
        ),
    )
    episode_cap: int = Field(
        500,
        gt=0,
        le=MAX_EPISODE_CAP,
        description=(
            "Steps after which a goto or collect episode is cut (a time limit), 1 .. 10^6 [ours]."
        ),
    )
    avoid_episode_cap: int = Field(
        20,
        gt=0,
        le=MAX_EPISODE_CAP,
        description="Steps of an avoid_mobj, avoid_sobj or avoid_minus episode, 1 .. 10^6 [ours].",
    )
    energy_episode_cap: int = Field(
        20,
        gt=0,
        le=MAX_EPISODE_CAP,
        description=(
            "Steps of an energy episode, 1 .. 10^6 [ours]; long episodes leave the states"
            " near full energy untrained (SPEC 2)."
        ),
    )
    energy_p_minus: float = Field(
        0.02,
        ge=0.0,
        le=1.0,
        description="Per-step probability of an Obj- touch in the energy sub-problem [ours].",
    )
    energy_p_plus: float = Field(
        0.02,
        ge=0.0,
        le=1.0,
        description="Per-step probability of an Obj+ pick-up in the energy sub-problem [ours].",
    )
    energy_depletion_reward: float = Field(
        -10.0,
        ge=-1000.0,
        le=1000.0,
        description="Reward of the step that empties the battery (terminal), -1000 .. 1000 [ours].",
    )
    attention_range: int = Field(
        DEFAULT_ATTENTION_RANGE,
        ge=1,
        le=MAX_ATTENTION_RANGE,
        description=(
            "R the avoid_minus and avoid_mobj maps are built for: their states are the cells"
            " closer than R, a (2R - 1) x (2R - 1) window; an agent acts only with maps of its"
            " own agent.attention_range, 1 .. 10 [paper: R = 3]."
        ),
    )
    avoid_mobj_horizon: int = Field(
        ONE_STEP_HORIZON,
        ge=ONE_STEP_HORIZON,
        le=MAX_MOBJ_HORIZON,
        description=(
            "Steps the avoid_mobj map looks ahead, 1 .. 8. 1 (default): SPEC 2's one-step map,"
            " the object at constant velocity, -10 on a collision [paper, read literally]; k"
            " >= 2: the k-step map, the object's moves drawn as the world draws them (turns,"
            " reversals, erratic pauses) and a move onto a cell the object reaches within k"
            " steps costs -10 times that probability [ours]; an agent acts only with maps of"
            " its own agent.avoid_mobj_horizon."
        ),
    )
    sobj_clutter_density: float = Field(
        0.15,
        ge=0.0,
        lt=1.0,
        description=(
            "avoid_sobj: probability that a cell the state does not show is a static"
            " object ('random clutter') [ours]."
        ),
    )
    minus_clutter_density: float = Field(
        0.1,
        ge=0.0,
        lt=1.0,
        description=(
            "avoid_minus: probability that a cell the state does not show is an Obj-"
            " ('random clutter') [ours]."
        ),
    )
    quality_reference: Literal["exact", "bfs"] = Field(
        "exact",
        description=(
            "Reference length of the path ratio: 'exact', the length of the exact value map's"
            " optimal path (so exact value maps score exactly 1; a"
            " learned path through an Obj- may score a little above 1), or 'bfs', the plain BFS"
            " shortest path (SPEC 2's definition, at most 1; an exact map that steps around an"
            " Obj- scores a little below 1) [ours]."
        ),
    )
    quality_max_steps: int = Field(
        500,
        gt=0,
        le=100_000,
        description=(
            "Greedy walks of the quality measure stop after this many steps, 1 .. 10^5 (SPEC 2)."
        ),
    )
    vi_tolerance: float = Field(
        1e-12,
        ge=0.0,
        le=1.0,
        description="Value iteration stops when no Q value changes by more than this, 0 .. 1.",
    )
    vi_max_sweeps: int = Field(
        100_000, gt=0, le=1_000_000, description="Value iteration gives up after this, 1 .. 10^6."
    )

    @model_serializer(mode="wrap")
    def _dump(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """Its fields, ``avoid_mobj_horizon`` left out at the one-step default.

        Fingerprints, value-map set names and written configs hash or hold this
        dump: runs at the default keep the ones they had before the option existed.
        """
        dumped: dict[str, Any] = handler(self)
        if dumped.get("avoid_mobj_horizon") == ONE_STEP_HORIZON:
            del dumped["avoid_mobj_horizon"]
        return dumped

    @field_validator("snapshots")
    @classmethod
    def _sorted_snapshots(cls, value: tuple[int, ...]) -> tuple[int, ...]:
        return tuple(sorted(distinct(value)))

    @model_validator(mode="after")
    def _energy_events_are_a_distribution(self) -> TrainingConfig:
        if self.energy_p_minus + self.energy_p_plus > 1.0:
            raise ValueError("energy_p_minus + energy_p_plus must not exceed 1")
        return self

    @model_validator(mode="after")
    def _snapshots_within_the_run(self) -> TrainingConfig:
        """Snapshots set with the iterations are not above them (as ``--snapshots`` refuses)."""
        if "snapshots" not in self.model_fields_set:
            return self  # the defaults: those above the run are dropped, with a note
        above = [count for count in self.snapshots if count > self.iterations]
        if above:
            raise ValueError(
                f"snapshots: {', '.join(map(str, above))} above the {self.iterations}"
                " iterations (snapshots must not exceed the run)"
            )
        return self

    def for_run(
        self, iterations: int | None = None, snapshots: Sequence[int] | None = None
    ) -> tuple[TrainingConfig, tuple[int, ...]]:
        """These settings with a run's own iteration count and snapshots, checked again.

        Snapshots given here must not exceed the run; configured ones above it are dropped.

        Args:
            iterations: The run's iterations (``iterations`` if None).
            snapshots: The run's snapshots (``snapshots`` if None).

        Returns:
            The settings, and the configured snapshots dropped for being above the run.

        Raises:
            ValueError: For a snapshot given here above the run, or a bad value.
        """
        total = iterations if iterations is not None else self.iterations
        dropped: tuple[int, ...] = ()
        if snapshots is not None:
            above = sorted({count for count in snapshots if count > total})
            if above:
                raise ValueError(
                    f"{', '.join(map(str, above))} above the run's iteration count, {total}"
                    " (snapshots must not exceed the run)"
                )
            counts = tuple(snapshots)
        else:
            dropped = tuple(count for count in self.snapshots if count > total)
            counts = tuple(count for count in self.snapshots if count <= total)
        settings = {**self.model_dump(), "iterations": total, "snapshots": counts}
        return TrainingConfig.model_validate(settings), dropped

    def checkpoints(self) -> tuple[int, ...]:
        """The snapshot counts up to ``iterations``, ending with ``iterations`` itself."""
        return tuple(sorted({c for c in self.snapshots if c < self.iterations} | {self.iterations}))
