"""Training the PPO point of reference with Stable-Baselines3 on the Gymnasium env (SPEC 5).

``attentional baseline ppo --steps N --out DIR`` calls :func:`train_ppo`:
SB3's ``PPO("MultiInputPolicy", ...)`` on the env of one layout (generated
moving objects, a new set each episode), its reward the env's (SPEC 1.2),
its input the scaled observation of :mod:`.policy`, for ``steps`` env steps
on the CPU. The policy's arrays are written to ``DIR/ppo.npz`` (numbers only)
with ``DIR/ppo.json``; SB3's own ``.zip`` is not written (a pickle inside:
loading one runs whatever code it holds). Acting needs only numpy
(:class:`~.policy.PpoPolicy`).

This module is the only one that imports Stable-Baselines3 and torch, and
only inside :func:`train_ppo`: without the extra ``baselines`` it is one
line saying how to install it. SB3 seeds Python's, numpy's and torch's
global generators from ``seed`` (its ``set_random_seed``); nothing in this
project draws from them, and the env has its own generator, seeded by SB3's
first reset.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from attentional import ENV_ID
from attentional.baselines.policy import (
    PpoPolicy,
    action_counts,
    input_space,
    load_policy,
    policy_input,
    save_policy,
)
from attentional.errors import InputError
from attentional.world.config import WorldConfig
from attentional.world.layout import Layout

MAX_PPO_STEPS = 100_000_000
"""The most env steps one training run takes."""


class PpoSettings(BaseModel):
    """How the PPO policy is trained. Defaults are SB3's PPO defaults unless marked."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    steps: int = Field(100_000, ge=1, le=MAX_PPO_STEPS, description="Env steps of training [ours].")
    seed: int = Field(0, ge=0, le=2**32 - 1, description="SB3's seed (and the env's) [ours].")
    n_steps: int = Field(2048, ge=2, le=1_000_000, description="Steps per rollout [SB3: 2048].")
    batch_size: int = Field(64, ge=2, le=1_000_000, description="Minibatch size [SB3: 64].")
    n_epochs: int = Field(10, ge=1, le=100, description="Epochs per rollout [SB3: 10].")
    learning_rate: float = Field(3e-4, gt=0.0, le=1.0, description="Adam step size [SB3: 3e-4].")
    gamma: float = Field(0.99, ge=0.0, lt=1.0, description="Discount [SB3: 0.99].")
    ent_coef: float = Field(0.0, ge=0.0, le=1.0, description="Entropy bonus [SB3: 0].")
    hidden: tuple[int, ...] = Field(
        (64, 64),
        min_length=1,
        max_length=8,
        description="Units of each hidden layer, tanh, policy and value apart [SB3: 64, 64].",
    )
    threads: int = Field(
        1, ge=1, le=64, description="Torch's CPU threads [ours: 1, the machine is shared]."
    )


@dataclass(frozen=True)
class TrainedPpo:
    """What a training run made.

    Attributes:
        path: The ``ppo.npz`` written.
        policy: The policy read back from it.
        steps: Env steps taken (SB3 takes whole rollouts: at least ``steps``).
        wall_seconds: Wall-clock time of ``learn``.
        cpu_seconds: CPU time of this process during ``learn``.
    """

    path: Path
    policy: PpoPolicy
    steps: int
    wall_seconds: float
    cpu_seconds: float


class PolicyObservation(gym.ObservationWrapper[dict[str, Any], Any, dict[str, Any]]):
    """The env with the network's input (:func:`~.policy.policy_input`) for observation."""

    def __init__(self, env: gym.Env[Any, Any], layout: Layout, world: WorldConfig) -> None:
        super().__init__(env)
        self.layout, self.world = layout, world
        self.observation_space = input_space(layout, world)

    def observation(self, observation: dict[str, Any]) -> dict[str, np.ndarray]:
        """The scaled input of one observation."""
        return policy_input(observation, self.layout, self.world)


def training_env(layout: Layout, world: WorldConfig) -> PolicyObservation:
    """The env PPO trains on: the layout, generated moving objects, the network's input."""
    return PolicyObservation(gym.make(ENV_ID, layout=layout, config=world), layout, world)


def _sb3() -> tuple[Any, Any]:
    try:
        import stable_baselines3
        import torch
    except ImportError:
        raise InputError(
            "stable-baselines3",
            "not installed: pip install -e '.[baselines]' (it brings torch)",
        ) from None
    return stable_baselines3, torch


def train_ppo(
    layout: Layout,
    world: WorldConfig,
    settings: PpoSettings,
    out: str | Path,
    on_progress: Callable[[int], None] | None = None,
) -> TrainedPpo:
    """Train a PPO policy on the env and write it to ``out`` (``ppo.npz``, ``ppo.json``).

    Raises:
        InputError: If Stable-Baselines3 is not installed, or ``out`` cannot be written.
    """
    sb3, torch = _sb3()
    torch.set_num_threads(settings.threads)
    env = training_env(layout, world)
    model = sb3.PPO(
        "MultiInputPolicy",
        env,
        n_steps=settings.n_steps,
        batch_size=settings.batch_size,
        n_epochs=settings.n_epochs,
        learning_rate=settings.learning_rate,
        gamma=settings.gamma,
        ent_coef=settings.ent_coef,
        policy_kwargs={"net_arch": {"pi": list(settings.hidden), "vf": list(settings.hidden)}},
        seed=settings.seed,
        device="cpu",
        verbose=0,
    )
    callback = _progress_callback(on_progress) if on_progress is not None else None
    wall, cpu = time.perf_counter(), time.process_time()
    model.learn(total_timesteps=settings.steps, callback=callback)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    arrays = {
        name: tensor.detach().cpu().numpy() for name, tensor in model.policy.state_dict().items()
    }
    info = {
        "layout": layout.name,
        "layout_hash": layout.content_hash(),
        "world": world.model_dump(mode="json"),
        "sensor_range": world.sensor_range,
        "action_counts": list(action_counts(world)),
        "steps": int(model.num_timesteps),
        "settings": settings.model_dump(mode="json"),
        "wall_seconds": wall,
        "cpu_seconds": cpu,
        "stable_baselines3": sb3.__version__,
        "torch": torch.__version__,
    }
    path = save_policy(out, arrays, info)
    return TrainedPpo(path, load_policy(path, layout, world), int(model.num_timesteps), wall, cpu)


def _progress_callback(on_progress: Callable[[int], None]) -> Any:
    """An SB3 callback that reports the env steps done (SB3 imported: called after _sb3)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Report(BaseCallback):
        def _on_step(self) -> bool:
            on_progress(int(self.num_timesteps))
            return True

    return Report()
