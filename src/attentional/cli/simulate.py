"""``attentional simulate``: one session of the Attentional Agent with saved value maps."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from attentional.cli.options import MAX_DELAY, finite_seconds
from attentional.engine.session_folder import SESSION_OUTPUTS
from attentional.errors import InputError, known_names, quoted
from attentional.io import check_output
from attentional.learning.levels import choose_level, parse_level
from attentional.sessions.config import MAX_PRETRAIN_STEPS, SEED_MAX
from attentional.viz.tables import print_table
from attentional.world.config import MAX_MOVING_OBJECTS

SIMULATE_OUTPUTS = (*SESSION_OUTPUTS, "provenance.json")
"""What ``simulate`` may write into its ``--out`` folder."""


def simulate(
    ctx: typer.Context,
    value_maps_dir: Annotated[
        Path, typer.Option("--value-maps", help="Folder written by `attentional train`.")
    ],
    out: Annotated[
        Path,
        typer.Option(
            "--out",
            help="Results folder: summary.json, trace.npz, config.toml, trajectory.png,"
            " attention.png and replay.html.",
        ),
    ],
    layout_ref: Annotated[
        str | None,
        typer.Option("--layout", help="Shipped layout name or layout file (default: fig2)."),
    ] = None,
    seed: Annotated[
        int, typer.Option(min=0, max=SEED_MAX, help="Seed of the world and the agent.")
    ] = 0,
    level: Annotated[
        str | None, typer.Option(help="Iteration count or 'exact' (default: the largest).")
    ] = None,
    moving: Annotated[
        int | None,
        typer.Option(
            min=0, max=MAX_MOVING_OBJECTS, help="Moving objects, 0 to 200 (default: 5-15 by seed)."
        ),
    ] = None,
    pretrain: Annotated[
        int | None,
        typer.Option(
            min=0,
            max=MAX_PRETRAIN_STEPS,
            help="Forward-model pre-training steps, 0 to 1000000"
            " (agent.forward_model_pretrain_steps).",
        ),
    ] = None,
    no_commitment: Annotated[
        bool,
        typer.Option(
            "--no-commitment", help="Pure per-step competition (ablation; agent.commitment=false)."
        ),
    ] = False,
    goals: Annotated[
        Path | None, typer.Option(help="A goals tree TOML (default: the shipped one).")
    ] = None,
    scenario: Annotated[
        Path | None,
        typer.Option(help="A scenario file: its layout and moving objects (instead of --layout)."),
    ] = None,
    config: Annotated[
        Path | None,
        typer.Option("--config", help="An experiment TOML: its [world] and [agent] are used."),
    ] = None,
    set_: Annotated[
        list[str] | None,
        typer.Option(
            "--set",
            metavar="<section.key=value>",
            help="Override a world or agent field: section.key=value (not one a flag sets).",
        ),
    ] = None,
    rule: Annotated[
        str | None,
        typer.Option(
            "--rule",
            help="Arbitration rule (SPEC 5): attention, priority, top_q, greatest_mass,"
            " greatest_mass_norm, negotiated_w, joint (default: agent.rule, attention; joint"
            " reads the folder's joint table: `attentional train --joint`).",
        ),
    ] = None,
    render: Annotated[str | None, typer.Option(help="'ansi': show the run live.")] = None,
    delay: Annotated[
        float,
        typer.Option(
            min=0.0,
            max=MAX_DELAY,
            callback=finite_seconds,
            help="Seconds between live frames, 0 to 10.",
        ),
    ] = 0.02,
    no_html: Annotated[
        bool, typer.Option("--no-html", help="Do not write the replay page (replay.html).")
    ] = False,
    no_plots: Annotated[
        bool,
        typer.Option("--no-plots", help="Do not draw trajectory.png and attention.png."),
    ] = False,
    replace_moving: Annotated[
        bool,
        typer.Option(
            "--replace-moving",
            help="With --scenario and --moving: replace the scenario's moving objects.",
        ),
    ] = False,
    force: Annotated[
        bool,
        typer.Option("--force", help="Replace the session already in --out."),
    ] = False,
) -> None:
    """Run one session (10 transport commands by default) and write its results folder.

    The folder holds what an experiment's holds for its traced simulation: the
    summary, the trace, the resolved [world] and [agent] settings (config.toml,
    which --config reads back), the path and attention plots, and the replay page.
    """
    from attentional.engine.folder import ResultsFolder
    from attentional.engine.session_folder import session_config_toml, write_session_folder
    from attentional.sessions.session import run_session

    if render not in (None, "ansi"):
        known = known_names(render, ["ansi"])
        raise InputError("--render", f"unknown mode {quoted(render)}{known}")
    check_output(out, folder=True)
    _check_contradictions(scenario, layout_ref, moving, replace_moving)
    flags: dict[str, tuple[str, Any]] = {}
    if pretrain is not None:
        flags["agent.forward_model_pretrain_steps"] = ("--pretrain", pretrain)
    if no_commitment:
        flags["agent.commitment"] = ("--no-commitment", False)
    if rule is not None:
        flags["agent.rule"] = ("--rule", rule)
    session = _session(
        value_maps_dir, layout_ref or "fig2", scenario, level, goals, config, set_, flags, moving,
        seed,
    )
    settings, layout, env, agent = session.settings, session.layout, session.env, session.agent
    on_step = _live_view(delay) if render == "ansi" else None
    with ResultsFolder(out, "simulate", SIMULATE_OUTPUTS) as folder:
        if folder.is_finished and not force:
            raise InputError(
                out, "holds an earlier session; pass --force to replace it, or use another --out"
            )
        _provenance(ctx, folder, settings, set_, session.loaded_maps, layout, goals)
        result = run_session(env, agent, seed=seed, on_step=on_step)
        summary = _summary(result.summary, layout.name, seed, session.level, env, settings.agent)
        assert result.trace is not None
        title = (
            f"{layout.name}, seed {seed}, value maps at {session.level}, rule {settings.agent.rule}"
        )
        written = write_session_folder(
            folder,
            result.trace.arrays(),
            summary,
            session_config_toml(settings.world, settings.agent),
            layout,
            moving_paths=[obj.path for obj in env.unwrapped.moving_objects],
            title=title,
            html=not no_html,
            plots=not no_plots,
        )
    print_session_summary(title, summary)
    Console(soft_wrap=True).print(
        f"wrote {', '.join(written)} in {out}/", markup=False, highlight=False
    )


@dataclass(frozen=True)
class _Session:
    """What one session is run with: its settings, layout, value maps, env and agent."""

    settings: Any
    layout: Any
    level: int | str
    loaded_maps: dict[str, Any]
    env: Any
    agent: Any


def _check_contradictions(
    scenario: Path | None, layout_ref: str | None, moving: int | None, replace_moving: bool
) -> None:
    """Refuse flags that say two things at once (one would be ignored, or silently win)."""
    if scenario is None:
        if replace_moving:
            raise InputError("--replace-moving", "replaces a scenario's objects: give --scenario")
        return
    if layout_ref is not None:
        raise InputError("--layout", "a scenario brings its layout: give --scenario or --layout")
    if moving is not None and not replace_moving:
        raise InputError(
            "--moving",
            "the scenario says its moving objects; --moving would replace them"
            " (add --replace-moving to do so)",
        )


def _session(
    value_maps_dir: Path,
    layout_ref: str,
    scenario: Path | None,
    level: str | None,
    goals: Path | None,
    config: Path | None,
    overrides: list[str] | None,
    flags: dict[str, tuple[str, Any]],
    moving: int | None,
    seed: int,
) -> _Session:
    """The settings (``--config``, ``--set`` and the flags), layout, value maps, env and agent."""
    import gymnasium as gym

    from attentional import ENV_ID
    from attentional.agent.tree import load_tree
    from attentional.arbitration import check_rule
    from attentional.attentional_agent import AttentionalAgent
    from attentional.learning.joint import JOINT
    from attentional.learning.joint_files import load_joint_table
    from attentional.learning.levels import load_level
    from attentional.sessions.config import load_config
    from attentional.world.layout import check_stations, load_layout
    from attentional.world.scenario import load_scenario

    if "agent.rule" in flags:
        check_rule(flags["agent.rule"][1], "--rule")
    settings = load_config(config, overrides, flags=flags, sections=("world", "agent"))
    check_rule(settings.agent.rule, "agent.rule")
    loaded = load_scenario(scenario) if scenario is not None else None
    layout = loaded.layout if loaded is not None else load_layout(layout_ref)
    # The world's needs' stations first: a missing one is the fault, not its value map.
    check_stations(layout, tuple(need.station for need in settings.world.needs))
    chosen = choose_level(value_maps_dir, parse_level(level) if level is not None else None)
    loaded_maps = load_level(
        value_maps_dir,
        layout,
        chosen,
        attention_range=settings.agent.attention_range,
        avoid_mobj_horizon=settings.agent.avoid_mobj_horizon,
        world=settings.world,
    )
    value_maps = {goal: value_map.q for goal, value_map in loaded_maps.items()}
    if settings.agent.rule == JOINT:
        value_maps[JOINT] = load_joint_table(value_maps_dir, layout, chosen, world=settings.world)
    tree = load_tree(goals)
    env = gym.make(ENV_ID, layout=layout, scenario=loaded, moving=moving, config=settings.world)
    agent = AttentionalAgent(
        layout, value_maps, tree=tree, config=settings.agent, world=settings.world, seed=seed
    )
    return _Session(settings, layout, chosen, loaded_maps, env, agent)


def print_session_summary(title: str, summary: dict[str, Any]) -> None:
    """A session's measures, one row each."""
    table = Table(title=title)
    table.add_column("measure")
    table.add_column("value", justify="right")
    for key, value in summary.items():
        table.add_row(key, str(value))
    print_table(Console(), table)


def _provenance(
    ctx: typer.Context,
    folder: Any,
    settings: Any,
    overrides: list[str] | None,
    value_maps: dict[str, Any],
    layout: Any,
    goals: Path | None,
) -> None:
    """``provenance.json``: the settings, the command, the layout's, tree's and maps' hashes."""
    from attentional.cli.options import rerun_command
    from attentional.engine.provenance import Invocation, checksum, record_provenance

    invocation = Invocation(rerun_command(ctx), tuple(overrides or ()))
    sums = {"value_maps": checksum(value_maps)}
    goals_ref = str(goals) if goals is not None else None
    record_provenance(folder, "simulate", settings, invocation, sums, layout, goals_ref)


def _summary(
    session: dict[str, Any],
    layout_name: str,
    seed: int,
    level: int | str,
    env: Any,
    agent_config: Any,
) -> dict[str, Any]:
    return {
        **session,
        "layout": layout_name,
        "seed": seed,
        "level": level,
        "moving_objects": len(env.unwrapped.moving_objects),
        "pretrain_steps": agent_config.forward_model_pretrain_steps,
        "commitment": agent_config.commitment,
        "rule": agent_config.rule,
    }


def _live_view(delay: float) -> Any:
    from attentional.viz.ansi import render_ansi

    def show(env: Any, agent: Any, decision: Any, info: dict[str, Any]) -> None:
        tree = agent.tree

        def name(goal_id: str | None) -> str:
            return tree[goal_id].name if goal_id is not None else "-"

        lines = [
            f"motor:   {name(decision.motor_goal)} / {name(decision.motor_leaf)}",
            f"gripper: {name(decision.gripper_leaf)}",
            "",
        ]
        for goal in tree.goals:
            depth = 0
            parent = goal.parent
            while parent is not None:
                depth, parent = depth + 1, parent.parent
            lines.append(
                f"{'  ' * depth}{goal.name:<{22 - 2 * depth}} {goal.priority:5.3f}"
                f"  S{goal.sensory_attention:4.2f} M{goal.motor_attention:4.2f}"
                f" B{goal.boundary_attention:4.2f}"
            )
        sys.stdout.write("\x1b[H\x1b[2J" + render_ansi(env.world, lines))
        sys.stdout.flush()
        if delay:
            time.sleep(delay)

    return show
