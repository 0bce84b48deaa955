"""Experiment configuration (SPEC 4): one validated TOML file, overridable from the CLI.

Every [ours] choice of SPEC.md is a field of one of the sections: ``world``
(:class:`~attentional.world.config.WorldConfig`), ``training``
(:class:`~attentional.learning.config.TrainingConfig`) and ``agent``
(:class:`~attentional.agent.config.AgentConfig`); ``experiment`` holds the
run itself, ``compare`` the comparison of arbitration rules (SPEC 5.1).
Unknown keys are refused. ``--set section.key=value`` overrides a
field (the value is read as TOML: ``--set agent.commitment=false``).

Where a field's value comes from, one rule: the default, then the ``--config``
file, then the command line, where a field is given once: a ``--set`` of a
field that a flag of the same command also sets (``--seed 3 --set
experiment.seed=4``) is refused, as are two ``--set`` of one field.

Types are strict: ``simulations = "2"``, ``commitment = "yes"`` or
``iterations = true`` are refused, not converted; every number is finite
(``nan`` and ``inf`` are refused) and every count has a documented range.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal, get_args

import tomli_w
from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    ValidationError,
    field_validator,
    model_serializer,
    model_validator,
)

from attentional.agent.config import AgentConfig, FmLearning
from attentional.errors import InputError, quoted, shortened
from attentional.inputs import (
    NotFinite,
    distinct,
    fault_message,
    field_hint,
    for_strict_validation,
    load_toml,
    locate_toml_key,
    read_text,
)
from attentional.learning.config import MAX_MOBJ_HORIZON, ONE_STEP_HORIZON, TrainingConfig
from attentional.learning.states import MAX_ATTENTION_RANGE
from attentional.world.config import MAX_MOVING_OBJECTS, WorldConfig
from attentional.world.routes import MAX_ROUTE_CHANGES

MAX_SIMULATIONS = 10_000
"""The most simulations of one run."""

SEED_MAX = 2**32 - 1
"""The largest seed (of a run's simulation 0, of ``simulate``, of ``train``)."""

MAX_PRETRAIN_STEPS = 1_000_000
"""The longest forward-model pre-training (steps), as ``agent.forward_model_pretrain_steps``."""

MAX_EXPERIENCE_STEPS = 100_000
"""The longest experience before a counted session (steps)."""

MAX_BOOTSTRAP_DRAWS = 10_000_000
"""The most bootstrap draws (resamples x simulations; about 160 MB at the most)."""

RouteChangesIn = Literal["every_session", "counted_session"]
"""Which sessions have the route changes: see :attr:`RunConfig.route_changes_in`."""

MAX_PATH_LENGTH = 4096
"""The longest file name accepted in a config (PATH_MAX on Linux)."""


def _printable(text: str) -> str:
    """A file name or layout name: no NUL, newline or other control character."""
    if not text.isprintable():
        raise ValueError("must not hold control characters (a NUL, a newline, a tab)")
    return text


FileName = Annotated[
    str, Field(min_length=1, max_length=MAX_PATH_LENGTH), AfterValidator(_printable)
]


def listed_once(values: tuple[Any, ...]) -> tuple[Any, ...]:
    """A list of names (or numbers) each given once.

    Raises:
        ValueError: Naming every value listed more than once.
    """
    repeated = sorted({str(value) for value in values if values.count(value) > 1})
    if repeated:
        raise ValueError(f"{', '.join(repeated)} listed more than once")
    return values


class RunConfig(BaseModel):
    """The run: how many simulations, on which layout, with which seeds and levels."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    layout: FileName = Field(
        "fig2",
        description=(
            "A shipped layout name, `generated:S[:RxC]`, a world family's `generated:FAMILY:S`"
            " or a layout file (at most 4096 characters); `generated:seed[:RxC]`: simulation"
            " i on its own generated layout, `generated:(seed + i)`, and"
            " `generated:FAMILY:seed` on `generated:FAMILY:(seed + i)` (SPEC 1.6)."
        ),
    )
    simulations: int = Field(
        50, ge=1, le=MAX_SIMULATIONS, description="Simulations, 1 to 10000 [paper: 50]."
    )
    seed: int = Field(
        0,
        ge=0,
        le=SEED_MAX,
        description="Simulation i uses seed `seed + i` for world and value maps; 0 to 2^32 - 1.",
    )
    replicate_seed: int | None = Field(
        None,
        ge=0,
        le=SEED_MAX,
        description=(
            "A second block of seeds in the same run: simulations `replicate_seed + i`, as"
            " many as the first block, every row and its paired differences reported on"
            " both blocks side by side; the blocks may not overlap (None: one block)"
            " [ours]."
        ),
    )
    moving: int | None = Field(
        None,
        ge=0,
        le=MAX_MOVING_OBJECTS,
        description="Moving objects per world, 0 to 200 (None: 5-15 by seed) [paper].",
    )
    route_changes: int = Field(
        0,
        ge=0,
        le=MAX_ROUTE_CHANGES,
        description=(
            "Route changes of each generated non-erratic moving object, at random steps in"
            " [200, 800] (SPEC 1.4 v2; 0: the paper's stationary world) [ours]."
        ),
    )
    route_changes_in: RouteChangesIn = Field(
        "every_session",
        description=(
            "Which sessions have the route changes of experiment.route_changes, each at its"
            " own steps in [200, 800] from its start: 'every_session' (default), the"
            " experience's sessions and the counted one alike; 'counted_session', the"
            " counted one only, the experience before it acting in the same world without"
            " them, so that the changes it meets are new to its forward models [ours,"
            " SPEC 4.3]."
        ),
    )
    experience_steps: int = Field(
        0,
        ge=0,
        le=MAX_EXPERIENCE_STEPS,
        description=(
            "Steps the robot first acts in the same world (same seed), keeping what its"
            " forward models learn, before the counted session starts from the start state,"
            " 0 to 100000 [ours, SPEC 3.5]."
        ),
    )
    experience_levels: tuple[Annotated[int, Field(ge=0, le=MAX_EXPERIENCE_STEPS)], ...] = Field(
        (0, 50, 100, 200, 500, 1000),
        min_length=1,
        max_length=20,
        description=(
            "Experience lengths of the forward-models experiment: its values of"
            " experiment.experience_steps, each a counted session of its own per simulation,"
            " learning mode and world, shown in increasing order; 1 to 20 lengths of 0 to"
            " 100000 steps [ours, SPEC 4.3]."
        ),
    )
    fm_modes: tuple[FmLearning, ...] = Field(
        get_args(FmLearning),
        min_length=1,
        max_length=len(get_args(FmLearning)),
        description=(
            "Forward-model learning modes the forward-models experiment compares, each"
            f" once (1-{len(get_args(FmLearning))}; default: every mode)."
        ),
    )
    fm_route_changes: int = Field(
        2,
        ge=0,
        le=MAX_ROUTE_CHANGES,
        description=(
            "Route changes per moving object in the forward-models experiment's worlds that"
            " change: 'route changes', in every session, and 'unseen route changes', in the"
            " counted session only (0: only the stationary world) [ours, SPEC 4.3]."
        ),
    )
    trace_simulation: int = Field(
        0,
        ge=0,
        le=MAX_SIMULATIONS - 1,
        description="The simulation whose trace and plots are kept (the last one if above).",
    )
    bootstrap_resamples: int = Field(
        10_000,
        ge=100,
        le=MAX_BOOTSTRAP_DRAWS // 100,
        description=(
            "Resamples of the 95% bootstrap intervals, 100 to 100000, and at most"
            " 10^7 / simulations."
        ),
    )
    goals: FileName | None = Field(
        None, description="A goals tree TOML file (the shipped one if unset)."
    )
    without_goals: tuple[Annotated[str, Field(min_length=1, max_length=64)], ...] = Field(
        (),
        max_length=64,
        description=(
            "Goals left out of the goals tree, with their sub-trees: top-level goals, or a"
            " selector's children (avoid_mobj); the other goals' weights unchanged (an"
            " ablation) [ours, SPEC 4.5]."
        ),
    )

    value_map_factors: dict[
        Annotated[str, Field(min_length=1, max_length=64)],
        Annotated[float, Field(gt=0.0, le=1e6)],
    ] = Field(
        default_factory=dict,
        max_length=64,
        description=(
            "Value maps multiplied by a factor before every session, by name"
            " (`{goto_B = 10.0}`: a reward-scale mismatch); each a value map of the layout,"
            " each factor in (0, 10^6] (empty: none scaled) [ours, SPEC 5.1]."
        ),
    )
    ppo_policy: FileName | None = Field(
        None,
        description=(
            "A PPO policy's ppo.npz (`attentional baseline ppo`, trained on this layout):"
            " sessions are acted by it instead of agent.rule, the value maps feeding only"
            " the goals' indices in the trace (unset: the attentional agent) [ours, SPEC 5]."
        ),
    )

    def blocks(self, simulations: int | None = None) -> tuple[tuple[int, ...], ...]:
        """The seeds of each block: ``seed + i``, then ``replicate_seed + i`` if set.

        Args:
            simulations: Simulations per block (default: :attr:`simulations`; a listed
                case may run fewer, the first of each block).
        """
        count = self.simulations if simulations is None else simulations
        starts = (self.seed,) if self.replicate_seed is None else (self.seed, self.replicate_seed)
        return tuple(tuple(range(start, start + count)) for start in starts)

    def seeds(self, simulations: int | None = None) -> dict[int, int]:
        """Every simulation's seed by its number, block by block.

        Simulation ``i`` of block ``b`` is number ``b * MAX_SIMULATIONS + i``: a block
        keeps its numbers when ``simulations`` grows (a run resumed with more).
        """
        return {
            number * MAX_SIMULATIONS + i: seed
            for number, block in enumerate(self.blocks(simulations))
            for i, seed in enumerate(block)
        }

    @model_validator(mode="after")
    def _blocks_apart(self) -> RunConfig:
        rep = self.replicate_seed
        if rep is not None:
            if self.seed < rep + self.simulations and rep < self.seed + self.simulations:
                raise ValueError(
                    f"experiment.replicate_seed: {rep} to {rep + self.simulations - 1} overlaps"
                    f" the first block's seeds {self.seed} to {self.seed + self.simulations - 1}"
                )
            if rep + self.simulations - 1 > SEED_MAX:
                raise ValueError(f"experiment.replicate_seed: its block ends above {SEED_MAX}")
        return self

    @field_validator("fm_modes")
    @classmethod
    def _check_fm_modes(cls, modes: tuple[FmLearning, ...]) -> tuple[FmLearning, ...]:
        return listed_once(modes)

    @field_validator("experience_levels")
    @classmethod
    def _each_once(cls, values: tuple[Any, ...]) -> tuple[Any, ...]:
        return distinct(values)

    @model_validator(mode="after")
    def _bootstrap_fits(self) -> RunConfig:
        if self.bootstrap_resamples * self.simulations > MAX_BOOTSTRAP_DRAWS:
            raise ValueError(
                f"bootstrap_resamples x simulations ({self.bootstrap_resamples} x"
                f" {self.simulations}) is above {MAX_BOOTSTRAP_DRAWS}"
            )
        return self


class CompareConfig(BaseModel):
    """The comparison of arbitration rules and its robustness studies (SPEC 5.1)."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    rules: tuple[Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")], ...] = Field(
        (),
        description=(
            "The rules compared, in this order (empty: every registered rule, in the order"
            " they were registered) [ours]."
        ),
    )
    scaled_value_map: str = Field(
        "goto_B",
        description=(
            "The value map scaled in the reward-scale study (its cases'"
            " experiment.value_map_factors) [SPEC 5.1]."
        ),
    )
    value_map_scale: float = Field(
        10.0,
        gt=0.0,
        le=1e6,
        description="The factor on that value map in the reward-scale study [SPEC 5.1: 10].",
    )
    route_changes: int = Field(
        2,
        ge=0,
        le=MAX_ROUTE_CHANGES,
        description=(
            "Route changes per moving object in the route-changes study, as"
            " experiment.route_changes (0: no such study) [ours, SPEC 4.3's 2]."
        ),
    )
    generated_layouts: int = Field(
        20,
        ge=0,
        le=1000,
        description=(
            "Generated layouts of the layout study: simulation i runs on generated:(seed + i)"
            " (0: no such study) [SPEC 5.1: 20]."
        ),
    )
    joint_on_generated: bool = Field(
        False,
        description=(
            "Run the joint rule in the generated-layouts study too: its exact table is solved"
            " by value iteration on each layout, about 25 s of CPU per 50x30 layout (20"
            " layouts: some 4 minutes on 2 cores); false: joint sits that study out, the"
            " reason in the table [ours]."
        ),
    )
    ppo_model: str | None = Field(
        None,
        min_length=1,
        max_length=4096,
        description=(
            "A PPO policy's ppo.npz (`attentional baseline ppo`, trained on experiment.layout):"
            " adds a 'ppo' row to the default and route-changes studies (its sessions acted"
            " by it, as experiment.ppo_policy); none: no such row [ours, SPEC 5's optional"
            " reference]."
        ),
    )
    tune_priority: tuple[Annotated[float, Field(ge=0.0, le=1.0)], ...] = Field(
        (),
        max_length=20,
        description=(
            "Thresholds (agent.priority_low_energy, shares of the capacity) that the default"
            " study tries for the priority rule, each a row of its own: the best at each level"
            " on the first block of seeds (most full sessions, then fewest steps) is the"
            " tuned baseline, reported on both blocks and paired with attention; needs"
            " experiment.replicate_seed (empty: no tuning) [ours]."
        ),
    )
    baseline: dict[
        Annotated[str, Field(min_length=1, max_length=200)], str | int | float | bool
    ] = Field(
        default_factory=dict,
        max_length=64,
        description=(
            'A sweep\'s baseline row, by grid values (`{"agent.rule" = "priority"}`):'
            " every grid point is paired with the point of the same values but these, and"
            " its paired differences over the same seeds go to paired.csv and paired.md"
            " (empty: no pairs) [ours]."
        ),
    )
    timing_simulations: int = Field(
        3,
        ge=0,
        le=1000,
        description=(
            "Simulations (exact value maps) whose decisions are timed for each rule, in the"
            " main process after the runs; wall-clock, so not part of the same-bytes"
            " guarantee (0: no timing) [ours]."
        ),
    )

    @field_validator("rules", "tune_priority")
    @classmethod
    def _check_rules(cls, values: tuple[Any, ...]) -> tuple[Any, ...]:
        return listed_once(values)


class BenchmarkConfig(BaseModel):
    """The benchmark: every world family against every rule, on two blocks of seeds (SPEC 5.2)."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    families: tuple[Annotated[str, Field(pattern=r"^[a-z][a-z0-9-]{0,39}$")], ...] = Field(
        (),
        description=(
            "The world families, in table order (empty: every registered family:"
            " attentional world generate --family) [ours]."
        ),
    )
    rules: tuple[Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")], ...] = Field(
        (),
        description=(
            "The rules on the leaderboard, in this order (empty: every registered rule);"
            " attention is the reference of the paired differences [ours]."
        ),
    )
    tune_shares: tuple[Annotated[float, Field(ge=0.0, le=1.0)], ...] = Field(
        (0.3, 0.58),
        max_length=10,
        description=(
            "The thresholds the tuned priority tries, a share of every need's capacity,"
            " each with every rotation of the needs' order; the best on the first block"
            " (most sessions survived, then most deliveries, then fewest steps) is the"
            " tuned row (empty: no tuned row) [ours]."
        ),
    )
    learned: bool = Field(
        True,
        description=(
            "Run every rule with learned value maps (training.iterations) beside the exact"
            " ones [ours]."
        ),
    )
    joint_exact: bool = Field(
        False,
        description=(
            "Run the joint rule with its exact table too: solved by value iteration on each"
            " layout, about 25 s of CPU per 50x30 layout; false: joint runs with its learned"
            " table only, the reason in the leaderboard [ours]."
        ),
    )

    @field_validator("families", "rules", "tune_shares")
    @classmethod
    def _each_once(cls, values: tuple[Any, ...]) -> tuple[Any, ...]:
        return listed_once(values)


class ExperimentConfig(BaseModel):
    """Everything an experiment run depends on; written back resolved as ``config.toml``.

    The attention range R is one setting: given as ``agent.attention_range`` or
    ``training.attention_range``, it is both (the avoid maps are built for the
    agent's R); both given must agree. So is the Avoid MObj map's horizon,
    ``agent.avoid_mobj_horizon`` and ``training.avoid_mobj_horizon``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    experiment: RunConfig = RunConfig()
    world: WorldConfig = WorldConfig()
    training: TrainingConfig = TrainingConfig()
    agent: AgentConfig = AgentConfig()
    compare: CompareConfig = CompareConfig()
    benchmark: BenchmarkConfig = BenchmarkConfig()

    @model_serializer(mode="wrap")
    def _without_default_benchmark(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        # Written only when it is not the default: the configs (and records) of the other
        # experiments keep their bytes.
        data: dict[str, Any] = handler(self)
        if self.benchmark == BenchmarkConfig():
            data.pop("benchmark", None)
        return data

    @model_validator(mode="before")
    @classmethod
    def _one_setting_for_agent_and_maps(cls, data: Any) -> Any:
        """R (or the horizon) given in one of agent and training is that of both.

        The maps are built for the agent.
        """
        if not isinstance(data, dict):
            return data
        agent, training = data.get("agent", {}), data.get("training", {})
        if not isinstance(agent, dict) or not isinstance(training, dict):
            return data
        copied = dict(data)
        for key, is_valid in _SHARED_SETTINGS.items():
            # Only a valid value is copied: a bad one is reported where the user gave it.
            if key in agent and key not in training and is_valid(agent[key]):
                copied["training"] = training = {**training, key: agent[key]}
            elif key in training and key not in agent and is_valid(training[key]):
                copied["agent"] = agent = {**agent, key: training[key]}
        return copied

    @model_validator(mode="after")
    def _maps_for_the_agents_range(self) -> ExperimentConfig:
        if self.agent.attention_range != self.training.attention_range:
            raise ValueError(
                f"agent.attention_range: is {self.agent.attention_range}, but the avoid maps"
                f" are built for training.attention_range = {self.training.attention_range}"
                " (give one of them, or both the same)"
            )
        if self.agent.avoid_mobj_horizon != self.training.avoid_mobj_horizon:
            raise ValueError(
                f"agent.avoid_mobj_horizon: is {self.agent.avoid_mobj_horizon}, but the"
                " avoid_mobj map is trained for training.avoid_mobj_horizon ="
                f" {self.training.avoid_mobj_horizon} (give one of them, or both the same)"
            )
        fault = self.agent.priority_fault(self.world)
        if fault is not None:
            raise ValueError(f"agent.{fault[0]}: {fault[1]}")
        return self

    def levels(self) -> list[int | str]:
        """The training levels of Fig. 3: each checkpoint, then ``"exact"``."""
        return [*self.training.checkpoints(), "exact"]

    def to_toml(self) -> str:
        """The resolved configuration as TOML (None fields and empty tables left out)."""
        document = self.model_dump(mode="json", exclude_none=True)
        for section in document.values():
            for name in [name for name, value in section.items() if value == {}]:
                del section[name]  # read back as its default, the same empty table
        return tomli_w.dumps(document)


def _is_attention_range(value: Any) -> bool:
    return type(value) is int and 1 <= value <= MAX_ATTENTION_RANGE


def _is_mobj_horizon(value: Any) -> bool:
    return type(value) is int and ONE_STEP_HORIZON <= value <= MAX_MOBJ_HORIZON


_SHARED_SETTINGS = {
    "attention_range": _is_attention_range,
    "avoid_mobj_horizon": _is_mobj_horizon,
}
"""The settings of both the agent and the maps it acts with: given in one, they are both's."""


Flags = dict[str, tuple[str, Any]]
"""Fields set by a command's own flags: ``{"experiment.seed": ("--seed", 3)}``."""

_TYPE_WORDS = {"valid tuple": "valid array", "valid dictionary": "valid table"}


def load_config(
    path: str | Path | None = None,
    overrides: list[str] | None = None,
    defaults: dict[str, dict[str, Any]] | None = None,
    flags: Flags | None = None,
    sections: tuple[str, ...] | None = None,
) -> ExperimentConfig:
    """Read a config file (or the defaults), apply ``--set`` overrides and flags, validate.

    Args:
        path: A TOML file; None for the defaults.
        overrides: ``section.key=value`` strings, the value in TOML syntax.
        defaults: Values applied under the file (e.g. a command's own defaults).
        flags: Fields that the command's own flags set; a ``--set`` of one of them
            is refused.
        sections: The sections a ``--set`` may name (all if None): a command that
            reads only some of them refuses a ``--set`` it would ignore.

    Raises:
        InputError: ``FILE:LINE:COL: what is wrong`` for the file, ``--set ...: what is
            wrong`` for an override, ``--flag: what is wrong`` for a flag; a fault that
            lies between fields (one above another) names the ``--set`` or flag that
            set one of them, if any did.
    """
    document: dict[str, Any] = {key: dict(value) for key, value in (defaults or {}).items()}
    text = ""
    source = str(path) if path is not None else "<defaults>"
    if path is not None:
        text = read_text(path, "config")
        _merge(document, load_toml(text, source))
    return _validated(document, text, source, overrides or [], flags or {}, sections)


def load_training_config(path: str | Path | None) -> tuple[TrainingConfig, WorldConfig]:
    """The training and world settings of a config file (``attentional train --config``).

    The file is an experiment config (any of its sections as a table: it is
    read and checked whole by :func:`load_config`, and its ``training`` and
    ``world`` are returned), or the :class:`TrainingConfig` fields alone at
    the top level (with the default world). Either way strictly: no value is
    converted, and NaN and infinity are refused.

    Raises:
        InputError: ``FILE:LINE:COL: what is wrong``.
    """
    if path is None:
        return TrainingConfig(), WorldConfig()
    source = str(path)
    text = read_text(path, "config")
    loaded = load_toml(text, source)
    if any(isinstance(loaded.get(name), dict) for name in ExperimentConfig.model_fields):
        config = _validated(_merge({}, loaded), text, source, [], {}, None)
        return config.training, config.world
    try:
        return TrainingConfig.model_validate(for_strict_validation(loaded), strict=True), (
            WorldConfig()
        )
    except NotFinite as error:
        raise _located(error.loc, "must be a finite number", {}, text, source) from None
    except RecursionError:
        raise InputError(source, "values nested too deeply") from None
    except ValidationError as error:
        raise _validation_fault(error, {}, text, source, TrainingConfig) from None


def validate_document(
    document: dict[str, Any],
    text: str,
    source: str,
    overrides: list[str] | None = None,
    sections: tuple[str, ...] | None = None,
) -> ExperimentConfig:
    """An experiment config from tables already read (a sweep file less its ``[sweep]``).

    As :func:`load_config` after reading the file: ``overrides`` are applied to a copy
    of ``document``, then it is validated strictly; faults are named in ``text``.

    Raises:
        InputError: As :func:`load_config`.
    """
    copied = {
        key: dict(value) if isinstance(value, dict) else value for key, value in document.items()
    }
    return _validated(copied, text, source, overrides or [], {}, sections)


def _merge(document: dict[str, Any], loaded: dict[str, Any]) -> dict[str, Any]:
    """Lay a file's tables over ``document`` (in place), key by key within a table."""
    for section, values in loaded.items():
        if isinstance(values, dict) and isinstance(document.get(section), dict):
            document[section].update(values)
        else:
            document[section] = values
    return document


def _validated(
    document: dict[str, Any],
    text: str,
    source: str,
    overrides: list[str],
    flags: Flags,
    sections: tuple[str, ...] | None,
) -> ExperimentConfig:
    """Apply the ``--set`` overrides and the flags to a document and validate it, strictly."""
    given: dict[str, str] = {}  # "section.key" -> where on the command line
    for override in overrides:
        where = f"--set {shortened(override)}"
        section, key, value = _parse_override(override, where, sections)
        dotted = f"{section}.{key}"
        if dotted in flags:
            raise InputError(
                where, f"{dotted} is also given by {flags[dotted][0]}; give one of them"
            )
        if dotted in given:
            raise InputError(where, f"{dotted} is also given by {given[dotted]}")
        given[dotted] = where
        table = document.setdefault(section, {})
        if not isinstance(table, dict):
            raise InputError(where, f"{quoted(section)} is not a section")
        table[key] = value
    for dotted, (flag, value) in flags.items():
        section, key = dotted.split(".")
        table = document.setdefault(section, {})
        if isinstance(table, dict):
            table[key] = value
        given.setdefault(dotted, flag)
    try:
        prepared = for_strict_validation(document)
        return ExperimentConfig.model_validate(prepared, strict=True)
    except NotFinite as error:
        raise _located(error.loc, "must be a finite number", given, text, source) from None
    except RecursionError:
        raise InputError(source, "values nested too deeply") from None
    except ValidationError as error:
        raise _validation_fault(error, given, text, source) from None


_FIELD_PATH = re.compile(r"[A-Za-z_]\w*(\.\w+)*")


def _validation_fault(
    error: ValidationError,
    given: dict[str, str],
    text: str,
    source: str,
    model: type[BaseModel] | None = None,
) -> InputError:
    """Pydantic's first fault as one line, named where its value came from.

    ``model``: the one validated, for the field closest to an unknown one
    (default :class:`ExperimentConfig`).
    """
    first = error.errors()[0]
    loc = tuple(first["loc"])
    message = fault_message(first)
    for word, toml_word in _TYPE_WORDS.items():
        message = message.replace(word, toml_word)
    # A check of the whole config names the field it is about first: "agent.x: ...".
    named, found, rest = message.partition(": ")
    at_section = len(loc) == 1 and named.startswith(f"{loc[0]}.")
    if found and _FIELD_PATH.fullmatch(named) and (not loc or at_section):
        loc, message = tuple(named.split(".")), rest
    if loc == ("experiment", "map") and first["type"] == "extra_forbidden":
        message = "'map' is now 'layout'"
    elif first["type"] == "extra_forbidden" and loc:
        message += field_hint(model or ExperimentConfig, loc)
    return _located(loc, message, given, text, source)


def _located(
    loc: tuple[Any, ...], message: str, given: dict[str, str], text: str, source: str
) -> InputError:
    """The error at ``loc``, named where that value came from: a --set, a flag or the file."""
    where = ".".join(str(part) for part in loc)
    full = f"{where}: {message}" if where else message
    if len(loc) >= 2:
        dotted = f"{loc[0]}.{loc[1]}"
        if dotted in given:
            return InputError(given[dotted], full)
    else:  # between fields of a section (or of sections): who set one of them?
        prefix = f"{loc[0]}." if loc else ""
        inside = [dotted for dotted in given if dotted.startswith(prefix)]
        named = [dotted for dotted in inside if dotted.split(".")[1] in message]
        if named or inside:
            return InputError(given[(named or inside)[-1]], full)
    line, col = locate_toml_key(text, loc[:2]) if text else (None, None)
    return InputError(source, full, line, col)


def _parse_override(
    override: str, where: str, sections: tuple[str, ...] | None
) -> tuple[str, str, Any]:
    if not override.isprintable():
        raise InputError(
            where, "holds a newline or another control character (one field per --set)"
        )
    if "=" not in override:
        raise InputError(where, "expected section.key=value")
    name, raw = (part.strip() for part in override.split("=", 1))
    if name.count(".") != 1:
        raise InputError(where, "expected section.key=value (one dot in the name)")
    section, key = name.split(".")
    if section not in ExperimentConfig.model_fields:
        known = ", ".join(ExperimentConfig.model_fields)
        raise InputError(where, f"unknown section {quoted(section)} (sections: {known})")
    if sections is not None and section not in sections:
        known = ", ".join(f"[{name}]" for name in sections)
        raise InputError(
            where, f"this command reads only {known} from --set (its flags set the rest)"
        )
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # a bare word: a string
    except RecursionError:
        raise InputError(where, "the value is nested too deeply") from None
    return section, key, value
