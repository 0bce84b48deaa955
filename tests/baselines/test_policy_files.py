"""A PPO policy's files edited by hand: taken with the same meaning, or refused in one line.

One edit of ``ppo.npz`` (an array's dtype or shape, a value, a layer removed or
added, a header claiming 10^12 elements) or of ``ppo.json`` (a field removed,
added, of another type or out of range): :func:`load_policy` gives a policy
that acts as the file says, or one :class:`~attentional.errors.InputError`.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from attentional import ENV_ID
from attentional.baselines.policy import load_policy, policy_input
from attentional.errors import InputError
from attentional.world.config import WorldConfig
from tests.agent.conftest import LANE, layout_of
from tests.baselines.conftest import east_then_west
from tests.hostile import verdict
from tests.npz_edits import Edit, edited, edits, write_edited

LAYOUT = layout_of(LANE, "lane")
_FOLDER = Path(tempfile.mkdtemp(prefix="policy-"))
VALID_PATH = east_then_west(_FOLDER, LAYOUT)
with np.load(VALID_PATH, allow_pickle=False) as _data:
    VALID = {name: _data[name] for name in _data.files}
SIDECAR = json.loads((_FOLDER / "ppo.json").read_text("utf-8"))


def _features() -> dict[str, np.ndarray]:
    env = gym.make(ENV_ID, layout=LAYOUT, moving=0)
    observation, _ = env.reset(seed=0)
    return policy_input(observation, LAYOUT, WorldConfig())


FEATURES = _features()
EXPECTED = load_policy(VALID_PATH, LAYOUT, WorldConfig()).logits(FEATURES)


@settings(max_examples=50, deadline=None)
@given(edit=edits(list(VALID)), compressed=st.booleans())
def test_an_edited_ppo_npz_acts_as_written_or_is_refused_in_one_line(
    edit: Edit, compressed: bool
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "ppo.npz"
        arrays = edited(VALID, edit)
        write_edited(path, arrays, compressed)
        (Path(folder) / "ppo.json").write_text(json.dumps(SIDECAR), "utf-8")
        policy = verdict("ppo.npz", lambda: load_policy(path, LAYOUT, WorldConfig()))
        if policy is not None:  # the layers the file holds, run as it holds them
            assert not compressed  # the file is written stored; compressed is refused
            logits = policy.logits(FEATURES)
            assert logits.shape == EXPECTED.shape and np.all(np.isfinite(logits)), edit


SIDECAR_VALUES: tuple[Any, ...] = (None, -1, 0, 3, 21, 2**70, 1.5, "5", True, [9, 3], [], {})


@settings(max_examples=50, deadline=None)
@given(
    key=st.sampled_from([*sorted(SIDECAR), "extra"]),
    change=st.sampled_from(["drop", "set"]),
    value=st.sampled_from(SIDECAR_VALUES),
)
def test_an_edited_ppo_json_is_taken_or_refused_in_one_line(
    key: str, change: str, value: Any
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "ppo.npz"
        path.write_bytes(VALID_PATH.read_bytes())
        sidecar = dict(SIDECAR)
        if change == "drop":
            sidecar.pop(key, None)
        else:
            sidecar[key] = value
        (Path(folder) / "ppo.json").write_text(json.dumps(sidecar), "utf-8")
        policy = verdict("ppo.json", lambda: load_policy(path, LAYOUT, WorldConfig()))
        if policy is not None:
            np.testing.assert_array_equal(policy.logits(FEATURES), EXPECTED)


def test_a_layer_without_its_bias_is_one_line(tmp_path: Path) -> None:
    arrays = {k: v for k, v in VALID.items() if k != "mlp_extractor.policy_net.0.bias"}
    np.savez(tmp_path / "ppo.npz", **arrays)
    (tmp_path / "ppo.json").write_text(json.dumps(SIDECAR), "utf-8")
    with pytest.raises(InputError, match=r"holds half of layer mlp_extractor\.policy_net\.0"):
        load_policy(tmp_path, LAYOUT)


def test_a_header_claiming_10_to_the_12_elements_is_refused_before_anything_is_allocated(
    tmp_path: Path,
) -> None:
    arrays: dict[str, Any] = dict(VALID)
    arrays["action_net.weight"] = ("huge", (10**6, 10**6), "<f4")
    write_edited(tmp_path / "ppo.npz", arrays, compressed=False)
    (tmp_path / "ppo.json").write_text(json.dumps(SIDECAR), "utf-8")
    with pytest.raises(InputError, match=r"action_net\.weight\.npy claims shape"):
        load_policy(tmp_path, LAYOUT)
