"""``attentional world rollout``: a seeded shortest-path baseline session, as ANSI frames."""

from __future__ import annotations

import sys
import time
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from attentional.cli.options import MAX_DELAY, finite_seconds
from attentional.sessions.config import SEED_MAX
from attentional.viz.tables import print_table
from attentional.world.config import MAX_MOVING_OBJECTS

MAX_ROLLOUT_STEPS = 1_000_000
"""The longest baseline session of ``world rollout``."""


def rollout(
    layout_ref: Annotated[
        str,
        typer.Option("--layout", help="A shipped layout name, generated:S[:RxC] or a layout file."),
    ] = "fig2",
    seed: Annotated[
        int,
        typer.Option(
            min=0, max=SEED_MAX, help="Seed of the world (moving objects, pauses), 0 to 2^32 - 1."
        ),
    ] = 0,
    moving: Annotated[
        int | None,
        typer.Option(
            min=0,
            max=MAX_MOVING_OBJECTS,
            help="Number of moving objects, 0 to 200 (default: 5-15 from the seed).",
        ),
    ] = None,
    steps: Annotated[
        int, typer.Option(min=1, max=MAX_ROLLOUT_STEPS, help="Steps to run at most, to 10^6.")
    ] = 5000,
    every: Annotated[
        int,
        typer.Option(
            min=0, max=MAX_ROLLOUT_STEPS, help="Show a frame every N steps (0: none), to 10^6."
        ),
    ] = 250,
    delay: Annotated[
        float,
        typer.Option(
            min=0.0,
            max=MAX_DELAY,
            callback=finite_seconds,
            help="Seconds to pause after a frame, 0 to 10.",
        ),
    ] = 0.0,
) -> None:
    """Run one seeded session on a layout with the shortest-path baseline, shown as ANSI frames."""
    import gymnasium as gym

    from attentional import ENV_ID
    from attentional.agent.baseline import ShortestPathPolicy

    env = gym.make(ENV_ID, layout=layout_ref, moving=moving, render_mode="ansi")
    observation, _ = env.reset(seed=seed)
    world_env = env.unwrapped
    policy = ShortestPathPolicy(world_env.layout)  # type: ignore[attr-defined]
    totals = {
        "reward": 0.0,
        "collisions_mobj": 0,
        "collisions_sobj": 0,
        "touched_plus": 0,
        "touched_minus": 0,
        "recharges": 0,
    }
    min_energy = int(observation["energy"][0])
    outcome = "truncated"
    for step in range(1, steps + 1):
        observation, reward, terminated, truncated, info = env.step(policy.act(observation))
        totals["reward"] += float(reward)
        totals["collisions_mobj"] += info["collisions_mobj"]
        totals["collisions_sobj"] += info["collisions_sobj"]
        totals["touched_plus"] += int(info["touched_plus"])
        totals["touched_minus"] += int(info["touched_minus"])
        totals["recharges"] += int(info["recharge"])
        min_energy = min(min_energy, int(observation["energy"][0]))
        if every and (step % every == 0 or terminated or truncated):
            sys.stdout.write(str(env.render()) + "\n")
            if delay:
                time.sleep(delay)
        if terminated or truncated:
            outcome = "depleted" if info["depleted"] else ("success" if terminated else "truncated")
            break
    table = Table(title=f"{layout_ref}, seed {seed}: shortest-path baseline (no attention)")
    table.add_column("measure")
    table.add_column("value", justify="right")
    rows = [
        ("outcome", outcome),
        ("steps", str(info["steps"])),
        ("deliveries", str(info["deliveries"])),
        ("moving objects", str(len(world_env.moving_objects))),  # type: ignore[attr-defined]
        ("MObj collisions", str(totals["collisions_mobj"])),
        ("SObj bumps", str(totals["collisions_sobj"])),
        ("Obj+ collected", str(totals["touched_plus"])),
        ("Obj- touched", str(totals["touched_minus"])),
        ("recharges at C", str(totals["recharges"])),
        ("lowest energy", str(min_energy)),
        ("total reward", f"{totals['reward']:.0f}"),
    ]
    for name, value in rows:
        table.add_row(name, value)
    print_table(Console(), table)
