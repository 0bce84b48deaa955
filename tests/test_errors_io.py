"""Project errors and atomic writes."""

import os
import pickle
import stat

import pytest

from attentional.errors import InputError, known_names
from attentional.io import atomic_path, write_text_atomic


def test_an_input_error_survives_pickling_with_its_position():
    error = InputError("maps/x.toml", "bad key", 3, 7)
    copy = pickle.loads(pickle.dumps(error))
    assert isinstance(copy, InputError)
    assert str(copy) == "maps/x.toml:3:7: bad key"
    assert (copy.source, copy.message, copy.line, copy.col) == ("maps/x.toml", "bad key", 3, 7)


def test_atomic_writes_give_the_usual_mode_and_leave_nothing_on_failure(tmp_path):
    target = tmp_path / "out.txt"
    write_text_atomic(target, "first\n")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~mask
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half", encoding="utf-8")
        raise RuntimeError("interrupted")
    assert target.read_text(encoding="utf-8") == "first\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


def test_known_names_guess_the_closest_first():
    rules = ["attention", "priority", "top_q"]
    assert (
        known_names("atention", rules)
        == " (did you mean attention? known: attention, priority, top_q)"
    )
    assert known_names("zzzz", rules) == " (known: attention, priority, top_q)"
    gotos = ["goto_A", "goto_B", "goto_C"]
    assert known_names("goto_b", gotos).startswith(" (did you mean goto_B?")  # case aside
    assert known_names("agnt", ["agent", "world"], "sections") == (
        " (did you mean agent? sections: agent, world)"
    )
