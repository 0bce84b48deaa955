"""``attentional baseline``: train the deep-RL points of reference (SPEC 5, extra ``baselines``)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from attentional.io import check_output
from attentional.sessions.config import SEED_MAX

baseline_app = typer.Typer(
    help="Train the deep-RL point of reference (pip install -e '.[baselines]').",
    no_args_is_help=True,
)

MAX_STEPS = 100_000_000


@baseline_app.command("ppo", short_help="Train Stable-Baselines3 PPO on the env (extra baselines).")
def ppo(
    out: Annotated[Path, typer.Option("--out", help="Folder for ppo.npz and ppo.json.")],
    steps: Annotated[
        int, typer.Option(min=1, max=MAX_STEPS, help="Env steps of training, 1 to 10^8.")
    ] = 100_000,
    layout_ref: Annotated[
        str, typer.Option("--layout", help="A shipped layout name, generated:S or a file.")
    ] = "fig2",
    seed: Annotated[
        int, typer.Option(min=0, max=SEED_MAX, help="Training seed, 0 to 2^32 - 1.")
    ] = 0,
    config: Annotated[
        Path | None,
        typer.Option("--config", help="An experiment TOML: its [world] is the env's."),
    ] = None,
) -> None:
    """Train Stable-Baselines3 PPO on the env; write its policy's arrays (no pickle)."""
    from attentional.baselines.ppo import PpoSettings, train_ppo
    from attentional.sessions.config import load_config
    from attentional.world.layout import load_layout

    check_output(out, folder=True)
    world = load_config(config, sections=("world",)).world
    layout = load_layout(layout_ref)
    trained = train_ppo(layout, world, PpoSettings(steps=steps, seed=seed), out)
    Console(soft_wrap=True).print(
        f"wrote {trained.path}: PPO on {layout.name}, {trained.steps:,} steps in"
        f" {trained.wall_seconds:.0f} s ({trained.cpu_seconds:.0f} s CPU)"
    )
