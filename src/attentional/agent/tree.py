"""The goals tree as data: its TOML description, checks and intrinsic weights (SPEC 3.1).

The shipped description is ``attentional/data/goals.toml``; a user adds,
removes or reweights a goal by editing a copy and passing its path.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    ValidationError,
    ValidationInfo,
    model_serializer,
    model_validator,
)

from attentional.agent.conditions import check_condition
from attentional.errors import InputError, known_names
from attentional.inputs import (
    NotFinite,
    for_strict_validation,
    load_toml,
    locate_toml_key,
    read_text,
    validation_error,
)

GoalKind = Literal["sequence", "selector", "leaf"]

MAX_GOALS = 1000
"""The most goals of one tree."""
MAX_GOAL_VALUE = 1e6
"""The largest ``|value|`` of a goal (the shipped tree's largest is 20)."""
MAX_VALUE_TOTAL = 1e9
"""The largest ``value_total``."""
MAX_CONDITIONS = 16
"""The most conditions of one ``when``, ``complete_when`` or ``until``."""
DEFAULT_BOUNDARY_VARIABLE = "energy"
"""The internal variable a boundary map is read at unless a goal names another."""
MAX_NAME_LENGTH = 64
"""The longest goal id, value-map or behaviour name."""

Name = Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$", max_length=MAX_NAME_LENGTH)]
"""A goal id or a value map's name: a letter or ``_``, then letters, digits and ``_``."""
Conditions = Annotated[
    tuple[Annotated[str, Field(max_length=100)], ...], Field(max_length=MAX_CONDITIONS)
]
"""Conditions of a goal (``"not carrying"``, ...): at most 16 of at most 100 characters."""


class GoalCommitmentSpec(BaseModel):
    """A goal's own commitment (SPEC 3.4): what a switch to it suspends, and until when."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    suspends: Name
    until: Conditions = ()


class GoalSpec(BaseModel):
    """One goal of the tree, as written in the TOML description."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    id: Name = Field(description="Unique identifier, at most 64 characters.")
    label: str = Field("", max_length=200, description="Display name (the id when empty).")
    parent: Name | None = Field(None, description="The parent's id; none for a top-level goal.")
    kind: GoalKind = Field("leaf", description="sequence, selector or leaf.")
    value: float | None = Field(
        None,
        ge=-MAX_GOAL_VALUE,
        le=MAX_GOAL_VALUE,
        description=(
            "The goal's value, -10^6 to 10^6 (finite); W = |value| / sum |value| (paper section 4)."
        ),
    )
    behaviour: Name | None = Field(None, description="A leaf's behaviour (see BEHAVIOURS).")
    target: Literal["A", "B", "C", "W", "F", "H"] | None = Field(
        None,
        description=(
            "A goto leaf's terminal (A, B, C) or need's station (W, F, H); a dock leaf's"
            " station (C when unset)."
        ),
    )
    value_map: Name | None = Field(None, description="The value map a leaf acts with.")
    when: Conditions = Field((), description="Conditions that make a step current (at most 16).")
    complete_when: Conditions = Field(
        (), description="Conditions under which it is done (at most 16)."
    )
    boundary_map: Name | None = Field(None, description="Map whose value gives its B-AI (eq. 2).")
    boundary_variable: Name = Field(
        DEFAULT_BOUNDARY_VARIABLE,
        description=(
            "The internal variable its boundary map is read at, one row per level"
            " (see INTERNAL_VARIABLES; energy by default)."
        ),
    )
    motor_attention: Literal["children"] | None = Field(
        None, description='"children": own M-AI is the max of its children\'s raw M-AI.'
    )
    commitment: GoalCommitmentSpec | None = Field(
        None,
        description=(
            "A top-level goal's commitment: from a switch to it, `suspends` does not compete"
            " for the motor until `until` holds (SPEC 3.4; none: no commitment)."
        ),
    )

    @property
    def name(self) -> str:
        """The label, or the id when there is none."""
        return self.label or self.id

    @model_serializer(mode="wrap")
    def _dump(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """Its fields, ``boundary_variable`` left out when it is the default energy.

        A tree's fingerprint hashes its dump (``engine/provenance.py``): trees
        written before goals named their variable keep theirs.
        """
        dumped: dict[str, Any] = handler(self)
        if dumped.get("boundary_variable") == DEFAULT_BOUNDARY_VARIABLE:
            del dumped["boundary_variable"]
        if dumped.get("commitment", {}) is None:
            del dumped["commitment"]  # as trees written before goals held their own
        return dumped


class CommitmentSpec(BaseModel):
    """Which switch suspends which goal, and until when (SPEC 3.4 commitment).

    The tree's ``[commitment]`` table, naming its ``goal``; a goal's own
    ``commitment`` (:class:`GoalCommitmentSpec`) says the same of that goal.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    goal: Name
    suspends: Name
    until: Conditions = ()


class TreeSpec(BaseModel):
    """The whole TOML description of a goals tree."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    tie_order: tuple[Name, ...] = Field((), max_length=MAX_GOALS)
    value_total: float | None = Field(
        None,
        gt=0,
        le=MAX_VALUE_TOTAL,
        allow_inf_nan=False,
        description=(
            "The sum that W = |value| / sum divides by, above 0 and at most 10^9, and at"
            " least the sum of |value| over the tree's goals (no weight above 1 in all);"
            " unset: that sum [paper, section 4]. Set, a goal can be left out without"
            " changing the others' weights."
        ),
    )
    commitment: CommitmentSpec | None = None
    goal: tuple[GoalSpec, ...] = Field(min_length=1, max_length=MAX_GOALS)

    @model_validator(mode="after")
    def _check_structure(self, info: ValidationInfo) -> TreeSpec:
        """Ids, parents, behaviours, conditions, commitments and weights, each at its place.

        The internal variables a goal may watch are the energy and, when the tree is
        validated with a context ``{"variables": names}``, those names: the needs of a
        world (``world.needs``), whose monitors are added to a tree for that world
        (:mod:`attentional.agent.needs`).
        """
        from attentional.agent.behaviours import BEHAVIOURS
        from attentional.agent.homeostasis import INTERNAL_VARIABLES

        variables = [*INTERNAL_VARIABLES, *(info.context or {}).get("variables", ())]
        for index, name in enumerate(self.tie_order):
            if name in self.tie_order[:index]:
                raise ValueError(f"tie_order.{index}: {name!r} is listed twice (each goal once)")
        seen: dict[str, GoalSpec] = {}
        for index, spec in enumerate(self.goal):
            where = f"goal.{index}"
            if spec.id in seen:
                raise ValueError(f"{where}.id: duplicate goal id {spec.id!r}")
            if spec.parent is not None:
                parent = seen.get(spec.parent)
                if parent is None:
                    raise ValueError(
                        f"{where}.parent: parent {spec.parent!r} is not listed before it"
                    )
                if parent.kind == "leaf":
                    raise ValueError(f"{where}.parent: parent {spec.parent!r} is a leaf")
            if spec.boundary_variable not in variables:
                known = known_names(spec.boundary_variable, sorted(variables))
                raise ValueError(
                    f"{where}.boundary_variable: unknown internal variable"
                    f" {spec.boundary_variable!r}{known}"
                )
            if spec.kind == "leaf":
                if spec.behaviour is None:
                    raise ValueError(f"{where}.id: a leaf needs a behaviour")
                factory = BEHAVIOURS.get(spec.behaviour)
                if factory is None:
                    known = known_names(spec.behaviour, sorted(BEHAVIOURS))
                    raise ValueError(
                        f"{where}.behaviour: unknown behaviour {spec.behaviour!r}{known}"
                    )
                if factory.needs_value_map and spec.value_map is None:
                    raise ValueError(
                        f"{where}.behaviour: behaviour {spec.behaviour!r} needs a value_map"
                    )
                if factory.needs_target and spec.target is None:
                    raise ValueError(
                        f"{where}.behaviour: behaviour {spec.behaviour!r} needs a target"
                    )
            elif spec.behaviour is not None:
                raise ValueError(f"{where}.behaviour: a {spec.kind} has children, not a behaviour")
            for key, conditions in (("when", spec.when), ("complete_when", spec.complete_when)):
                for condition in conditions:
                    problem = check_condition(condition)
                    if problem:
                        raise ValueError(f"{where}.{key}: {problem}")
            seen[spec.id] = spec
        for spec in self.goal:
            if spec.kind != "leaf" and not any(child.parent == spec.id for child in self.goal):
                raise ValueError(f"goal {spec.id!r}: a {spec.kind} needs children")
        for goal_id in self.tie_order:
            if goal_id not in seen or seen[goal_id].parent is not None:
                raise ValueError(f"tie_order: {goal_id!r} is not a top-level goal")
        if self.commitment is not None:
            owner = seen.get(self.commitment.goal)
            if owner is not None and owner.commitment is not None:
                raise ValueError(
                    f"commitment: {self.commitment.goal!r} has a commitment of its own"
                    " (give one of them)"
                )
        own = {spec.id: f"goal.{index}.commitment" for index, spec in enumerate(self.goal)}
        for goal_id, commitment in self.commitments().items():
            where = own[goal_id] if commitment is not self.commitment else "commitment"
            for named in (goal_id, commitment.suspends):
                if named not in seen or seen[named].parent is not None:
                    raise ValueError(f"{where}: {named!r} is not a top-level goal")
            if commitment.suspends == goal_id:
                raise ValueError(f"{where}: {goal_id!r} cannot suspend itself")
            for condition in commitment.until:
                problem = check_condition(condition)
                if problem:
                    raise ValueError(f"{where}: {problem}")
        if not any(spec.value for spec in self.goal):
            raise ValueError("no goal has a non-zero value, so no weights can be computed")
        total = sum(abs(spec.value) for spec in self.goal if spec.value is not None)
        if self.value_total is not None and self.value_total < total:
            raise ValueError(
                f"value_total: {self.value_total:g} is below the sum of |value| over the"
                f" goals ({total:g}): the weights would add up to more than 1"
            )
        return self

    def commitments(self) -> dict[str, CommitmentSpec]:
        """Every commitment by the goal it belongs to, in description order.

        A goal's own ``commitment`` and the tree's ``[commitment]`` table are two
        ways of writing one; a goal has at most one.
        """
        own = {
            spec.id: CommitmentSpec(
                goal=spec.id, suspends=spec.commitment.suspends, until=spec.commitment.until
            )
            for spec in self.goal
            if spec.commitment is not None
        }
        if self.commitment is not None:
            own.setdefault(self.commitment.goal, self.commitment)
        order = {spec.id: index for index, spec in enumerate(self.goal)}
        return dict(sorted(own.items(), key=lambda item: order.get(item[0], -1)))

    def intrinsic_weights(self) -> dict[str, float]:
        """W of every goal: ``|value| / sum |value|``, inherited from the parent when unset."""
        total = self.value_total or sum(
            abs(spec.value) for spec in self.goal if spec.value is not None
        )
        weights: dict[str, float] = {}
        for spec in self.goal:
            if spec.value is not None:
                weights[spec.id] = abs(spec.value) / total
            elif spec.parent is not None:
                weights[spec.id] = weights[spec.parent]
            else:
                weights[spec.id] = 0.0
        return weights

    def without(self, goal_id: str) -> TreeSpec:
        """The tree without a goal and its sub-tree, the others' weights unchanged.

        The goal is a top-level one, or a selector's child (Avoid MObj under
        Collision-Avoidance) that is not its only one; a sequence's steps stay.

        Raises:
            ValueError: If ``goal_id`` is no goal of the tree, a sequence's step, its
                selector's only child, or commitment names it.
        """
        by_id = {g.id: g for g in self.goal}
        spec = by_id.get(goal_id)
        if spec is None:
            known = ", ".join(g.id for g in self.goal if g.parent is None)
            raise ValueError(f"{goal_id!r} is not a goal of the tree (top-level goals: {known})")
        if spec.parent is not None:
            if by_id[spec.parent].kind != "selector":
                raise ValueError(
                    f"{goal_id!r} is a step of the sequence {spec.parent!r} (a top-level goal"
                    " or a selector's child can be left out)"
                )
            if not any(g.parent == spec.parent and g.id != goal_id for g in self.goal):
                raise ValueError(f"{goal_id!r} is the only child of the selector {spec.parent!r}")
        if any(goal_id in (c.goal, c.suspends) for c in self.commitments().values()):
            raise ValueError(f"commitment names {goal_id!r}")
        removed = {goal_id}
        for goal in self.goal:
            if goal.parent in removed:
                removed.add(goal.id)
        total = sum(abs(g.value) for g in self.goal if g.value is not None)
        return TreeSpec.model_validate(
            {
                "tie_order": tuple(g for g in self.tie_order if g != goal_id),
                "commitment": self.commitment,
                "value_total": self.value_total or total,
                "goal": tuple(g for g in self.goal if g.id not in removed),
            },
            context={"variables": self.watched()},
        )

    def watched(self) -> tuple[str, ...]:
        """The internal variables its goals name (``boundary_variable``), in description order."""
        return tuple(dict.fromkeys(g.boundary_variable for g in self.goal))


DEFAULT_TREE = "goals.toml"


def load_tree(path: str | Path | None = None) -> TreeSpec:
    """Load and check a goals tree description (the shipped one when ``path`` is None).

    Raises:
        InputError: ``FILE:LINE:COL: what is wrong`` for the first fault.
    """
    if path is None:
        source = f"<package>/{DEFAULT_TREE}"
        text = resources.files("attentional.data").joinpath(DEFAULT_TREE).read_text("utf-8")
    else:
        source = str(path)
        text = read_text(path, "goals tree")
    return parse_tree(text, source)


def parse_tree(text: str, source: str = "<string>") -> TreeSpec:
    """Parse a goals tree description from TOML text.

    Raises:
        InputError: Naming the file, line and column of the first fault.
    """
    document = load_toml(text, source)
    try:
        # Strict: ``value = "20"`` or ``value = true`` is refused, not converted.
        return TreeSpec.model_validate(for_strict_validation(document), strict=True)
    except NotFinite as error:
        where = ".".join(str(part) for part in error.loc)
        line, col = locate_toml_key(text, error.loc)
        raise InputError(source, f"{where}: must be a finite number", line, col) from None
    except RecursionError:
        raise InputError(source, "values nested too deeply") from None
    except ValidationError as error:
        raise validation_error(error, source, text, model=TreeSpec) from None
