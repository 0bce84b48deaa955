"""A trained PPO policy without torch: its input, its weights in an ``.npz``, its greedy action.

**Input [ours].** The network reads the env's observation (SPEC 1.7), scaled
to ``[0, 1]`` so that no input dwarfs the others: ``position`` (row and
column over the layout's last ones), ``energy`` (over the battery),
``carrying``, ``deliveries`` (over the transport commands), and ``window``
one-hot over the observed classes (``NUM_OBSERVED_CLASSES x w x w``: the
moving objects in range are in it as ``MOBJ``). The moving objects' ids and
listed positions are left out: the window shows where they are, and an id
means nothing to a network. The keys are in sorted order, as a Gymnasium
``Dict`` space keeps them and Stable-Baselines3's ``MultiInputPolicy``
concatenates them.

**Network.** Stable-Baselines3's ``MultiInputPolicy`` for PPO: each input
flattened and concatenated, hidden layers with tanh (64 and 64 by default),
then one logit per motor action and per gripper action. Acting is greedy:
the motor and the gripper action of largest logit (its ``predict(...,
deterministic=True)``). The forward pass here is the policy's own, in
float32; :mod:`attentional.baselines.ppo` checks it against SB3's.

**Files.** ``ppo.npz`` holds the policy network's arrays by their
``state_dict`` names (numbers only: read with ``allow_pickle=False``), beside
``ppo.json``, what it was trained on and with. SB3's own ``.zip`` is a pickle
inside and is never written or read here.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from gymnasium import spaces
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from attentional.errors import InputError
from attentional.inputs import parse_json, read_bytes, read_json, validation_error
from attentional.io import atomic_path, write_json_atomic
from attentional.npz import ArraySpec, Free, NpzKind, read_npz
from attentional.world.config import WorldConfig
from attentional.world.grid import NUM_GRIPPER_ACTIONS, moves
from attentional.world.layout import Layout
from attentional.world.objects import NUM_OBSERVED_CLASSES

FORMAT = 1
"""The version of the ``ppo.json`` sidecar's layout."""
POLICY_FILE = "ppo.npz"
SIDECAR_FILE = "ppo.json"
MAX_POLICY_BYTES = 256 << 20
"""The largest ``ppo.npz`` read, bytes (the default network on fig2 takes about 1 MB)."""

INPUT_KEYS = ("carrying", "deliveries", "energy", "position", "window")
"""The network's inputs, in the order they are concatenated (sorted, as ``Dict`` keeps them)."""

_HIDDEN = re.compile(r"^mlp_extractor\.policy_net\.(\d+)\.(weight|bias)$")

MAX_LAYER_WIDTH = 1 << 16
"""The widest layer read (the input of the largest window, sensor range 20, is 15,134)."""

_LAYER = r"(mlp_extractor\.(policy|value)_net\.\d+|action_net|value_net)"
POLICY_ARRAYS = NpzKind(
    "PPO policy",
    patterns=(
        (_LAYER + r"\.weight", ArraySpec("float", (Free(MAX_LAYER_WIDTH), Free(MAX_LAYER_WIDTH)))),
        (_LAYER + r"\.bias", ArraySpec("float", (Free(MAX_LAYER_WIDTH),))),
    ),
    max_bytes=MAX_POLICY_BYTES,
    stored=True,
)
"""``ppo.npz``: SB3's policy and value layers by their ``state_dict`` names, float32, stored
uncompressed (so that its arrays cannot declare more than the file holds)."""


class PolicySidecar(BaseModel):
    """``ppo.json``: what a policy was trained on and with; written and read through this model."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)

    format: int = Field(FORMAT, ge=FORMAT, le=FORMAT, description="The sidecar's format (1).")
    layout: str = Field(max_length=4096, description="The layout's name.")
    layout_hash: str = Field(max_length=128, description="Its content hash.")
    sensor_range: int = Field(ge=1, le=20, description="The world's sensor range, cells.")
    action_counts: list[Annotated[int, Field(gt=0, le=1000)]] = Field(
        min_length=2, max_length=2, description="Motor and gripper actions."
    )
    steps: int = Field(ge=0, description="Environment steps trained.")
    world: dict[str, Any] | None = Field(None, description="The world's settings.")
    settings: dict[str, Any] | None = Field(None, description="PPO's settings.")
    wall_seconds: float | None = Field(None, ge=0.0, description="Training time, s.")
    cpu_seconds: float | None = Field(None, ge=0.0, description="Its CPU time, s.")
    stable_baselines3: str | None = Field(None, description="SB3's version.")
    torch: str | None = Field(None, description="torch's version.")


def input_space(layout: Layout, world: WorldConfig) -> spaces.Dict:
    """The network's input space for a layout and world (every part float32 in ``[0, 1]``)."""
    width = 2 * world.sensor_range + 1
    shapes = {
        "carrying": (1,),
        "deliveries": (1,),
        "energy": (1,),
        "position": (2,),
        "window": (NUM_OBSERVED_CLASSES, width, width),
    }
    return spaces.Dict(
        {key: spaces.Box(0.0, 1.0, shape, np.float32) for key, shape in shapes.items()}
    )


def policy_input(
    observation: dict[str, Any], layout: Layout, world: WorldConfig
) -> dict[str, np.ndarray]:
    """The network's input from one observation of the env (see the module docstring)."""
    rows, cols = layout.shape
    window = np.asarray(observation["window"], dtype=np.int64)
    one_hot = (window[None, :, :] == np.arange(NUM_OBSERVED_CLASSES)[:, None, None]).astype(
        np.float32
    )
    row, col = (int(v) for v in observation["position"])
    return {
        "carrying": np.array([float(observation["carrying"])], dtype=np.float32),
        "deliveries": np.array(
            [min(1.0, int(observation["deliveries"]) / world.transport_commands)],
            dtype=np.float32,
        ),
        "energy": np.array([int(observation["energy"][0]) / world.max_energy], dtype=np.float32),
        "position": np.array([row / max(1, rows - 1), col / max(1, cols - 1)], dtype=np.float32),
        "window": one_hot,
    }


def action_counts(world: WorldConfig) -> tuple[int, int]:
    """``(motor actions, gripper actions)``: the env's ``MultiDiscrete`` sizes."""
    return len(moves(world.connectivity)), NUM_GRIPPER_ACTIONS


@dataclass(frozen=True)
class PpoPolicy:
    """A trained PPO policy network, run forward in numpy.

    Attributes:
        hidden: ``(weight, bias)`` of each hidden layer (tanh after each), float32.
        output: ``(weight, bias)`` of the action logits, float32.
        counts: Motor and gripper actions (the logits' split).
        info: What ``ppo.json`` says (layout, world, training steps, times, versions).
    """

    hidden: tuple[tuple[np.ndarray, np.ndarray], ...]
    output: tuple[np.ndarray, np.ndarray]
    counts: tuple[int, int]
    info: dict[str, Any] = field(default_factory=dict)

    def logits(self, features: dict[str, np.ndarray]) -> np.ndarray:
        """The action logits for one input (:func:`policy_input`)."""
        x = np.concatenate([features[key].reshape(-1) for key in INPUT_KEYS]).astype(np.float32)
        for weight, bias in self.hidden:
            x = np.tanh(weight @ x + bias)
        weight, bias = self.output
        result: np.ndarray = weight @ x + bias
        return result

    def act(self, features: dict[str, np.ndarray]) -> tuple[int, int]:
        """The greedy ``(motor, gripper)`` for one input (first of equal logits)."""
        logits = self.logits(features)
        motor = self.counts[0]
        return int(np.argmax(logits[:motor])), int(np.argmax(logits[motor:]))


def save_policy(out: str | Path, arrays: dict[str, np.ndarray], info: dict[str, Any]) -> Path:
    """Write ``ppo.npz`` (the arrays, uncompressed) and ``ppo.json`` into ``out``, atomically.

    Returns:
        The ``.npz`` path.
    """
    folder = Path(out)
    path = folder / POLICY_FILE
    stored = {name: np.asarray(array, dtype=np.float32) for name, array in arrays.items()}
    savez: Any = np.savez  # its stubs read a ``**`` of arrays as its allow_pickle flag
    with atomic_path(path, suffix=".npz") as tmp, tmp.open("wb") as handle:
        savez(handle, **stored)
    sidecar = PolicySidecar.model_validate({"format": FORMAT, **info})
    write_json_atomic(folder / SIDECAR_FILE, sidecar.model_dump(mode="json", exclude_none=True))
    return path


@dataclass(frozen=True)
class PolicyFiles:
    """The bytes of a policy's ``ppo.npz`` and ``ppo.json``, read once.

    A driver reads them and gives them to the nodes of a cluster with each task, so
    that every node acts the policy it checked, whether or not the files are there.

    Attributes:
        path: The ``ppo.npz`` as the driver found it (it names both files in errors).
        npz: Its bytes.
        sidecar: The bytes of the ``ppo.json`` beside it.
    """

    path: Path
    npz: bytes
    sidecar: bytes


def policy_paths(path: str | Path) -> tuple[Path, Path]:
    """A policy's ``ppo.npz`` and ``ppo.json``, from the ``.npz`` or the folder holding it."""
    path = Path(path)
    npz = path / POLICY_FILE if path.is_dir() else path
    return npz, npz.with_name(SIDECAR_FILE)


def read_policy_files(path: str | Path) -> PolicyFiles:
    """Both files of a policy, read as they are (:func:`load_policy` checks what they hold).

    Raises:
        InputError: If either is missing, not a regular file, unreadable or too large.
    """
    npz, sidecar = policy_paths(path)
    return PolicyFiles(
        npz,
        read_bytes(npz, "PPO policy", "no such PPO policy file", MAX_POLICY_BYTES),
        read_bytes(sidecar, "PPO policy sidecar", "no such file (written beside ppo.npz)"),
    )


def load_policy(
    path: str | Path,
    layout: Layout | None = None,
    world: WorldConfig | None = None,
    given: PolicyFiles | None = None,
) -> PpoPolicy:
    """Read a policy written by :func:`save_policy` (its ``ppo.npz``, or the folder).

    Args:
        path: The ``.npz`` or the folder holding it and its ``ppo.json``.
        layout: If given, the policy must have been trained on this layout.
        world: If given, its sensor range and actions must be this world's.
        given: The two files' bytes, read elsewhere (:func:`read_policy_files`): they are
            checked and used instead of the files at ``path``.

    Raises:
        InputError: One line naming the file and what is wrong.
    """
    if given is not None:  # nothing is read here: the files may not be on this machine
        npz, sidecar = given.path, given.path.with_name(SIDECAR_FILE)
        info = parse_json(given.sidecar, sidecar, "PPO policy sidecar")
    else:
        npz, sidecar = policy_paths(path)
        try:
            info = read_json(sidecar, "PPO policy sidecar")
        except FileNotFoundError:
            raise InputError(sidecar, "no such file (written beside ppo.npz)") from None
    if not isinstance(info, dict) or info.get("format") != FORMAT:
        raise InputError(sidecar, f"not a PPO policy sidecar of format {FORMAT}")
    try:
        checked = PolicySidecar.model_validate(info)
    except ValidationError as error:
        raise validation_error(error, sidecar) from None
    info = checked.model_dump(mode="json", exclude_none=True)
    if layout is not None and info.get("layout_hash") != layout.content_hash():
        raise InputError(
            npz, f"was trained on layout {info.get('layout')!r}, not on {layout.name!r}"
        )
    arrays = _read_arrays(npz, None if given is None else given.npz)
    hidden = []
    for index in sorted({int(m.group(1)) for m in map(_HIDDEN.match, arrays) if m}):
        prefix = f"mlp_extractor.policy_net.{index}"
        layer = [arrays.get(f"{prefix}.{part}") for part in ("weight", "bias")]
        if layer[0] is None or layer[1] is None:
            raise InputError(npz, f"holds half of layer {prefix} (its weight and bias go together)")
        hidden.append((layer[0], layer[1]))
    if "action_net.weight" not in arrays or "action_net.bias" not in arrays:
        raise InputError(npz, "holds no action_net arrays (not a PPO policy)")
    counts = (checked.action_counts[0], checked.action_counts[1])
    policy = PpoPolicy(
        tuple(hidden), (arrays["action_net.weight"], arrays["action_net.bias"]), counts, info
    )
    _check_shapes(policy, npz, info, world)
    return policy


def policy_digest(path: str | Path) -> str:
    """The first 16 hex digits of the SHA-256 of a policy's ``ppo.npz`` and ``ppo.json``.

    Raises:
        InputError: If either cannot be read.
    """
    digest = hashlib.sha256()
    for part in policy_paths(path):
        try:
            digest.update(part.read_bytes())
        except OSError as error:
            raise InputError(part, f"cannot be read: {error.strerror or error}") from None
    return digest.hexdigest()[:16]


def _read_arrays(npz: Path, data: bytes | None) -> dict[str, np.ndarray]:
    """The finite arrays of a ``ppo.npz`` (a file, or its bytes), as float32.

    Read through :data:`POLICY_ARRAYS`: every header is checked before anything is read.
    """
    if data is None:
        try:
            size = npz.stat().st_size
        except OSError:
            raise InputError(npz, "no such PPO policy file") from None
    else:
        size = len(data)
    if size > MAX_POLICY_BYTES:
        raise InputError(npz, f"is {size} bytes, more than a PPO policy's {MAX_POLICY_BYTES}")
    try:
        arrays = read_npz(npz, "PPO policy", POLICY_ARRAYS, data=data)
    except FileNotFoundError:
        raise InputError(npz, "no such PPO policy file") from None
    for name, array in arrays.items():
        if array.dtype != np.float32:
            raise InputError(npz, f"array {name!r} is {array.dtype}, not float32")
    return arrays


def _check_shapes(
    policy: PpoPolicy, npz: Path, info: dict[str, Any], world: WorldConfig | None
) -> None:
    """Every layer fits the next, the input the observation, the output the actions."""
    if world is not None:
        if info.get("sensor_range") != world.sensor_range:
            raise InputError(npz, f"was trained with sensor range {info.get('sensor_range')}")
        if tuple(policy.counts) != action_counts(world):
            raise InputError(npz, f"acts on {policy.counts} actions, not {action_counts(world)}")
    width = 2 * int(info.get("sensor_range", 0)) + 1
    size = 5 + NUM_OBSERVED_CLASSES * width * width
    for weight, bias in (*policy.hidden, policy.output):
        if weight.ndim != 2 or weight.shape[1] != size or bias.shape != (weight.shape[0],):
            raise InputError(npz, "its layers do not fit together (not this project's policy)")
        size = weight.shape[0]
    if size != sum(policy.counts):
        raise InputError(npz, f"gives {size} logits, not {sum(policy.counts)}")
