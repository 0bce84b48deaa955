"""What the comparison of rules runs (SPEC 5.1): its studies, and each study's rules and levels.

Every registered rule of ``compare.rules`` runs at the levels of its study's
value maps: the last learned one and ``exact`` in ``default``, ``exact`` in the
robustness studies. Two rows differ:

- ``joint`` acts from a table of its own, so it has no goto_B map to scale:
  it sits out ``scaled``, and ``generated`` unless ``compare.joint_on_generated``
  (its exact table is solved on each layout); it sits out every study when its
  table on ``experiment.layout`` and ``world`` would be too large to make
  (:func:`~attentional.learning.joint_space.joint_refusal`: the needs beside
  energy multiply its states);
- ``ppo``, when ``compare.ppo_model`` names a policy, has one level, ``trained``,
  and runs in ``default`` and ``route_changes`` only (no value map to scale, and
  a network trained on one layout).

A rule that sits a study out is listed with its reason in that study's table.
"""

from __future__ import annotations

from attentional.learning.files import EXACT
from attentional.learning.joint import JOINT
from attentional.learning.joint_space import joint_refusal
from attentional.sessions.config import ExperimentConfig
from attentional.sessions.simulation import _layout, layout_at_seed

STUDIES = ("default", "scaled", "route_changes", "generated")
"""The studies, in table order (their place is part of each interval's stream)."""

PPO = "ppo"
"""The PPO policy's row (:mod:`attentional.baselines`), not a registered rule."""
TRAINED = "trained"
"""The PPO policy's one level: as trained."""

JOINT_NOT_SCALED = (
    "one table over the whole task: no goto_B map to scale (the whole table times a factor"
    " makes the same greedy choices)"
)
JOINT_NOT_GENERATED = (
    "compare.joint_on_generated is false: its exact table is solved on each layout"
    " (about 25 s of CPU on 50x30)"
)
PPO_NOT_SCALED = "a network trained on the env's reward: no value map to scale"
PPO_NOT_GENERATED = "a network trained on experiment.layout only (none per generated layout)"


TUNED_RULE = "priority"
"""The baseline ``compare.tune_priority`` tunes."""

TUNED_ROW = "priority (tuned)"
"""The tuned baseline's row in the paired differences."""


def tuning_candidates(config: ExperimentConfig) -> dict[str, float]:
    """The tuned rule's candidate rows of the default study, by row name: ``priority@0.45``."""
    if TUNED_RULE not in config.compare.rules:
        return {}
    return {f"{TUNED_RULE}@{share:g}": share for share in config.compare.tune_priority}


def compared_rules(config: ExperimentConfig) -> tuple[str, ...]:
    """The rows of the comparison: ``compare.rules``, then ``ppo`` when a policy is named."""
    return (*config.compare.rules, *((PPO,) if config.compare.ppo_model else ()))


def skipped_rules(config: ExperimentConfig, study: str) -> dict[str, str]:
    """The compared rules a study does not run, with why (the table says so)."""
    skipped: dict[str, str] = {}
    rules = compared_rules(config)
    refusal = _joint_refusal(config) if JOINT in rules else None
    if refusal is not None:
        skipped[JOINT] = refusal
    elif JOINT in rules:
        if study == "scaled":
            skipped[JOINT] = JOINT_NOT_SCALED
        elif study == "generated" and not config.compare.joint_on_generated:
            skipped[JOINT] = JOINT_NOT_GENERATED
    if PPO in rules and study in ("scaled", "generated"):
        skipped[PPO] = PPO_NOT_SCALED if study == "scaled" else PPO_NOT_GENERATED
    return skipped


def _joint_refusal(config: ExperimentConfig) -> str | None:
    """Why the joint table of ``experiment.layout`` (simulation 0's) is not made, or None."""
    layout = _layout(layout_at_seed(config.experiment.layout, config.experiment.seed))
    return joint_refusal(layout, config.world)


def study_rules(config: ExperimentConfig, study: str) -> tuple[str, ...]:
    """The rules a study runs: :func:`compared_rules` but :func:`skipped_rules`, in order."""
    skipped = skipped_rules(config, study)
    return tuple(rule for rule in compared_rules(config) if rule not in skipped)


def map_levels(config: ExperimentConfig, study: str) -> list[str]:
    """The value maps' levels of a study: the last learned one and exact in ``default``."""
    if study == "default":
        return [str(config.training.iterations), EXACT]
    return [EXACT]


def rule_levels(config: ExperimentConfig, study: str, rule: str) -> list[str]:
    """The levels at which ``rule`` runs in ``study`` (``trained`` for ``ppo``)."""
    return [TRAINED] if rule == PPO else map_levels(config, study)


def study_levels(config: ExperimentConfig, study: str) -> list[str]:
    """Every level of a study's table, in order: the maps' levels, then ``trained``."""
    levels = list(map_levels(config, study))
    if PPO in study_rules(config, study):
        levels.append(TRAINED)
    return levels


def study_sessions(config: ExperimentConfig, study: str) -> list[tuple[str, str]]:
    """``(rule, level)`` of every session a study runs per simulation, in table order.

    The default study's last rows are the tuned rule's candidates (:func:`tuning_candidates`).
    """
    sessions = [
        (rule, level)
        for rule in study_rules(config, study)
        for level in rule_levels(config, study, rule)
    ]
    if study == "default":
        levels = map_levels(config, study)
        sessions += [(row, level) for row in tuning_candidates(config) for level in levels]
    return sessions


def session_key(study: str, rule: str, level: str) -> str:
    """The key of one session in a record: ``STUDY/RULE/LEVEL``."""
    return f"{study}/{rule}/{level}"


def with_rule(config: ExperimentConfig, rule: str) -> ExperimentConfig:
    """The same configuration with another arbitration rule."""
    return config.model_copy(update={"agent": config.agent.model_copy(update={"rule": rule})})
