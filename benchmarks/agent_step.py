"""The agent's decision time per step against the environment's step time, in one process.

fig2 with 15 moving objects and exact value maps; the env is made with
``gymnasium.make``. Both are timed over the same session: each step, the
time of ``agent.act(observation)`` and the time of ``env.step(action)``.
Prints both per-step figures and their ratio (goal: the decision costs at
most 3x an environment step; stretch 2x).

Run: ``.venv/bin/python benchmarks/agent_step.py [--sessions N]``
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym

from attentional import ENV_ID
from attentional.attentional_agent import AttentionalAgent
from attentional.learning.config import TrainingConfig
from attentional.learning.training import exact_value_maps
from attentional.world.config import WorldConfig
from attentional.world.layout import load_layout


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sessions", type=int, default=5, help="sessions (seeds 0..N-1)")
    args = parser.parse_args()
    layout = load_layout("fig2")
    value_maps = exact_value_maps(layout, TrainingConfig(), WorldConfig())
    env = gym.make(ENV_ID, layout=layout, moving=15)
    agent = AttentionalAgent(layout, value_maps, seed=0)
    act_time = step_time = 0.0
    steps = 0
    for seed in range(args.sessions):
        observation, _ = env.reset(seed=seed)
        agent.reset()
        done = False
        while not done:
            start = time.perf_counter()
            action, _ = agent.act(observation)
            middle = time.perf_counter()
            observation, _, terminated, truncated, _ = env.step(action)
            end = time.perf_counter()
            act_time += middle - start
            step_time += end - middle
            steps += 1
            done = terminated or truncated
    per_act = 1e6 * act_time / steps
    per_step = 1e6 * step_time / steps
    print(f"steps timed: {steps} over {args.sessions} sessions (fig2, 15 MObjs, exact maps)")
    print(f"agent decision: {per_act:8.1f} us/step")
    print(f"env step:       {per_step:8.1f} us/step")
    print(f"ratio: {per_act / per_step:.1f}x an environment step (goal: <= 3x)")


if __name__ == "__main__":
    main()
