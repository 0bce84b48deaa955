"""The summary of the Fig. 3 experiment (SPEC 4.1, 4.2): a row per level, then per-level tables.

A level is a training checkpoint (iterations per value map) or ``"exact"``; the
per-level tables are keyed by the level as a string (``"250000"``, ``"exact"``).
"""

from __future__ import annotations

from typing import ClassVar

from attentional.summaries.files import SummaryModel


class Fig3Row(SummaryModel):
    """One level's point of Fig. 3: the paper's ratio of path lengths, with its interval.

    Attributes:
        iterations: The level: training iterations per value map, or ``"exact"``.
        ratio: Mean over the simulations of the exact maps' mean recharge-cycle length
            over the same at this level, pooled (None: no simulation with a cycle in both).
        ci_low: Lower end of its 95% bootstrap interval (None: not defined).
        ci_high: Upper end of its 95% bootstrap interval (None: not defined).
        mean_of_ratios: Mean of the per-simulation ratios.
        mean_ratio_shortest: Mean of BFS-shortest over actual cycle length.
        simulations_with_recharge: Simulations with a recharge cycle at both levels.
        mean_deliveries: Mean deliveries per session.
        ratio_steps: The same ratio with every step of a cycle counted, waiting and
            docking included (SPEC 4.1 v2), pooled over the same simulations.
        ratio_steps_ci_low: Lower end of its 95% bootstrap interval (None: not defined).
        ratio_steps_ci_high: Upper end of its 95% bootstrap interval (None: not defined).
    """

    iterations: int | str
    ratio: float | None
    ci_low: float | None
    ci_high: float | None
    mean_of_ratios: float | None
    mean_ratio_shortest: float | None
    simulations_with_recharge: int
    mean_deliveries: float | None
    ratio_steps: float | None
    ratio_steps_ci_low: float | None
    ratio_steps_ci_high: float | None


class Switching(SummaryModel):
    """The switching summary of SPEC 4.2 (v2) over one level's sessions.

    Attributes:
        switching_success: Share of simulations whose every Power Monitor episode was
            closed by Transport after energy was gained, never depleted.
        simulations_without_switch: Simulations with no Power Monitor episode.
        episodes: Power Monitor episodes over every session.
        episodes_succeeded: Share of the episodes that succeeded (None: no episode).
        episodes_full: Share of the episodes that recharged fully (None: no episode).
        episodes_uncounted: Episodes still open when their session ended.
        handovers_per_recharge: Handovers per recharge (None: no recharge).
    """

    switching_success: float | None
    simulations_without_switch: int
    episodes: int
    episodes_succeeded: float | None
    episodes_full: float | None
    episodes_uncounted: int
    handovers_per_recharge: float | None


class SessionOutcomes(SummaryModel):
    """How one level's sessions ended, and their means per session.

    Attributes:
        success: Sessions that delivered every command.
        truncated: Sessions stopped at ``world.max_steps``.
        depleted: Sessions whose energy ran out.
        mean_steps: Mean steps per session.
        mean_recharges: Mean recharges per session.
        mean_switches_to_power: Mean switches to Power Monitor per session.
        mean_bumps_sobj: Mean bumps into static objects per session.
        mean_touches_minus: Mean touches of Obj- per session.
        steps_per_delivery: Steps per delivery, pooled over the sessions (None: no delivery).
        mean_dodging_steps: Mean steps per session whose motor an avoid goal held.
        mean_stays_with_move: Mean steps per session the robot stayed with a move open.
    """

    success: int
    truncated: int
    depleted: int
    mean_steps: float | None
    mean_recharges: float | None
    mean_switches_to_power: float | None
    mean_bumps_sobj: float | None
    mean_touches_minus: float | None
    steps_per_delivery: float | None
    mean_dodging_steps: float | None
    mean_stays_with_move: float | None


class Fig3Summary(SummaryModel):
    """What ``summary.json`` of a Fig. 3 folder holds.

    Attributes:
        simulations: Simulations per level.
        layout: The layout's name.
        fig3: A row per level, in training order, the exact level last.
        switching: Each level's switching summary, by level string.
        collision_probability: Each level's share of sessions with a collision.
        collisions_per_1000_steps: Each level's MObj collisions per 1000 steps (None: no step).
        sessions: How each level's sessions ended, by level string.
    """

    KIND: ClassVar[str] = "fig3"

    simulations: int
    layout: str
    fig3: tuple[Fig3Row, ...]
    switching: dict[str, Switching]
    collision_probability: dict[str, float | None]
    collisions_per_1000_steps: dict[str, float | None]
    sessions: dict[str, SessionOutcomes]
