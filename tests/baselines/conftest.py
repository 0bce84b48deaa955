"""A hand-made PPO policy: its greedy action worked out by hand (no training, no torch)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from attentional.baselines.policy import save_policy
from attentional.world.config import WorldConfig
from attentional.world.layout import Layout
from attentional.world.objects import NUM_OBSERVED_CLASSES

STAY, N, NE, E, SE, S, SW, W, NW = range(9)
NONE, PICK, DROP = range(3)
INPUTS = 5 + NUM_OBSERVED_CLASSES * 11 * 11
"""carrying, deliveries, energy, position (2), then the one-hot window (sensor range 5)."""


def east_then_west(folder: Path, layout: Layout, world: WorldConfig | None = None) -> Path:
    """A policy of one hidden layer of two units, written as ``attentional baseline`` does.

    ``h0 = tanh(10 * carrying)``, ``h1 = tanh(1)``. Motor logits: E ``h1 - 5 h0``,
    W ``5 h0``, the others 0; gripper logits: PICK ``h1``, DROP ``2 h0``, NONE 0.
    Empty-handed (h0 = 0, h1 = 0.76): E and PICK. Carrying (h0 = 1.00): E -4.24 and
    W 5, so W; DROP 2 against PICK 0.76, so DROP.
    """
    world = world if world is not None else WorldConfig()
    hidden_w = np.zeros((2, INPUTS), dtype=np.float32)
    hidden_w[0, 0] = 10.0  # carrying is the first input (the keys in sorted order)
    hidden_b = np.array([0.0, 1.0], dtype=np.float32)
    out_w = np.zeros((12, 2), dtype=np.float32)
    out_w[E] = (-5.0, 1.0)
    out_w[W] = (5.0, 0.0)
    out_w[9 + PICK] = (0.0, 1.0)
    out_w[9 + DROP] = (2.0, 0.0)
    arrays = {
        "mlp_extractor.policy_net.0.weight": hidden_w,
        "mlp_extractor.policy_net.0.bias": hidden_b,
        "action_net.weight": out_w,
        "action_net.bias": np.zeros(12, dtype=np.float32),
        "value_net.weight": np.zeros((1, 2), dtype=np.float32),
    }
    info = {
        "layout": layout.name,
        "layout_hash": layout.content_hash(),
        "sensor_range": world.sensor_range,
        "action_counts": [9, 3],
        "steps": 0,
    }
    return save_policy(folder, arrays, info)
