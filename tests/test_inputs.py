"""The one reader of pydantic faults (FILE:LINE:COL: where: what), and of a user's bytes."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated, Literal

import pytest
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from attentional.errors import InputError
from attentional.inputs import field_hint, read_bytes, validation_error


class Inner(BaseModel):
    model_config = ConfigDict(extra="forbid")

    rate: float = Field(0.5, le=1.0)


class Document(BaseModel):
    model_config = ConfigDict(extra="forbid")

    inner: Inner = Inner()
    count: int = 1

    @model_validator(mode="after")
    def _rate_and_count(self) -> Document:
        if self.count > 5 and self.inner.rate > 0.1:
            raise ValueError("inner.rate: must be at most 0.1 when count is above 5")
        return self


TEXT = "count = 9\n\n[inner]\nrate = 0.5\n"


def _fault(data: dict, **kwargs) -> str:
    with pytest.raises(ValidationError) as caught:
        Document.model_validate(data)
    return validation_error(caught.value, "x.toml", **kwargs).one_line()


def test_a_field_fault_names_its_file_line_column_and_path():
    text = "[inner]\nrate = 2.0\n"
    assert _fault({"inner": {"rate": 2.0}}, text=text) == (
        "x.toml:2:8: inner.rate: Input should be less than or equal to 1"
    )


def test_an_unknown_key_is_placed_too():
    text = "count = 1\nsurprise = 3\n"
    assert _fault({"count": 1, "surprise": 3}, text=text) == (
        "x.toml:2:12: surprise: unknown field"
    )


def test_a_model_check_that_names_a_field_is_placed_at_that_field():
    assert _fault({"count": 9, "inner": {"rate": 0.5}}, text=TEXT) == (
        "x.toml:4:8: inner.rate: must be at most 0.1 when count is above 5"
    )


def test_without_text_there_is_no_position():
    assert _fault({"count": "many"}) == (
        "x.toml: count: Input should be a valid integer, unable to parse string as an integer"
    )


def test_a_prefix_places_a_table_validated_alone():
    text = "[world]\n\n[inner]\nrate = 3\n"
    with pytest.raises(ValidationError) as caught:
        Inner.model_validate({"rate": 3})
    fault = validation_error(caught.value, "x.toml", text, prefix=("inner",))
    assert fault.one_line() == "x.toml:4:8: inner.rate: Input should be less than or equal to 1"


def test_a_fault_in_an_overridden_field_names_the_override():
    fault = _fault({"inner": {"rate": 2.0}}, text="", overrides=["inner.rate=2.0"])
    assert fault == "--set inner.rate=2.0: inner.rate: Input should be less than or equal to 1"


class Patrol(BaseModel):
    model_config = ConfigDict(extra="forbid")

    kind: Literal["patrol"]
    erratic: bool = False


class Loop(BaseModel):
    model_config = ConfigDict(extra="forbid")

    kind: Literal["loop"]
    clockwise: bool = True


class Scene(BaseModel):
    model_config = ConfigDict(extra="forbid")

    moving: list[Annotated[Patrol | Loop, Field(discriminator="kind")]] = []
    mode: Literal["sequence", "selector", "leaf"] = "leaf"
    inner: Inner | None = None


def _scene_fault(data: dict) -> str:
    with pytest.raises(ValidationError) as caught:
        Scene.model_validate(data)
    return validation_error(caught.value, "s.toml", model=Scene).one_line()


def test_an_unknown_key_says_the_closest_field_at_its_place():
    # Through an optional model, and through a list of a union (any member's fields).
    assert _scene_fault({"inner": {"rat": 1}}) == (
        "s.toml: inner.rat: unknown field (did you mean inner.rate?)"
    )
    assert _scene_fault({"moving": [{"kind": "patrol"}, {"kind": "loop", "clockwize": 1}]}) == (
        "s.toml: moving.1.loop.clockwize: unknown field (did you mean moving.1.clockwise?)"
    )
    assert _scene_fault({"moving": [{"kind": "patrol", "clock": 1}]}) == (
        "s.toml: moving.0.patrol.clock: unknown field"  # a loop's field, not a patrol's
    )
    assert field_hint(Scene, ("moving", 0, "eratic")) == " (did you mean moving.0.erratic?)"
    assert _scene_fault({"mood": "leaf"}) == "s.toml: mood: unknown field (did you mean mode?)"
    assert _scene_fault({"zzzz": 1}) == "s.toml: zzzz: unknown field"  # nothing close
    assert field_hint(Scene, ("inner", "rat"), prefix=("scene",)) == (
        " (did you mean scene.inner.rate?)"
    )


def test_a_mistyped_choice_says_the_closest():
    assert _scene_fault({"mode": "sequense"}) == (
        "s.toml: mode: Input should be 'sequence', 'selector' or 'leaf' (did you mean 'sequence'?)"
    )
    assert _scene_fault({"moving": [{"kind": "patrl"}]}).endswith(
        "expected tags: 'patrol', 'loop' (did you mean 'patrol'?)"
    )
    assert _scene_fault({"mode": "zzzz"}).endswith("'selector' or 'leaf'")


def test_read_bytes_reads_a_regular_file_whole_and_refuses_the_rest(tmp_path: Path) -> None:
    blob = tmp_path / "blob.npz"
    blob.write_bytes(b"\x00\x01binary\xff")
    assert read_bytes(blob, "PPO policy") == b"\x00\x01binary\xff"
    with pytest.raises(InputError, match=r"blob.npz: the PPO policy file is larger than 5 bytes"):
        read_bytes(blob, "PPO policy", max_bytes=5)
    with pytest.raises(InputError, match=r"gone.npz: no such PPO policy file$"):
        read_bytes(tmp_path / "gone.npz", "PPO policy")
    pipe = tmp_path / "pipe.npz"
    os.mkfifo(pipe)  # opening it would wait for a writer: it is refused before
    with pytest.raises(InputError, match=r"pipe.npz: cannot read the PPO policy: not a regular"):
        read_bytes(pipe, "PPO policy")
