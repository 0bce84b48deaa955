"""``attentional value-maps show``, run in-process on value maps of a tiny layout."""

from __future__ import annotations

import pytest

from attentional.cli import main
from tests.cli.conftest import train
from tests.learning.conftest import ROOMS_15X10

PNG = b"\x89PNG\r\n\x1a\n"

SHOWN = (
    "goto_B-3000",
    "goto_B-exact",
    "energy-exact",
    "avoid_mobj-exact",
    "avoid_sobj-exact",
    "avoid_minus-exact",
)


@pytest.fixture
def maps(layout_file, tmp_path):
    """Every exact map of the tiny layout and goto_B learned to 3000 iterations."""
    out = tmp_path / "maps"
    assert main(["train", "--exact", "--layout", str(layout_file), "--out", str(out)]) == 0
    assert train(layout_file, out, "--value-maps", "goto_B") == 0
    return out


@pytest.mark.parametrize("name", SHOWN)
def test_show_draws_every_kind_of_value_map(name, maps, layout_file, tmp_path, capsys):
    png = tmp_path / f"{name}.png"
    args = ["value-maps", "show", str(maps / f"{name}.npz"), "--png", str(png)]
    assert main([*args, "--layout", str(layout_file)]) == 0
    assert png.read_bytes()[:8] == PNG
    assert f"wrote {png}" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("name", "lines"),
    [
        ("goto_B-3000", ["goto_B on tiny: 3000 iterations, q_learning, seed 4, 25 states x 9"]),
        (
            "goto_B-exact",
            [
                "goto_B on tiny: exact, value_iteration, 25 states x 9 actions",
                "greedy success 1.0000 (21/21 starts), path ratio 1.0000",
            ],
        ),
    ],
)
def test_show_describes_and_judges_a_goto_map(name, lines, maps, layout_file, capsys):
    capsys.readouterr()
    args = ["value-maps", "show", str(maps / f"{name}.npz"), "--layout", str(layout_file)]
    assert main(args) == 0
    text = capsys.readouterr().out
    for line in lines:
        assert line in text


def test_show_errors(layout_file, tmp_path, capsys):
    out = tmp_path / "maps"
    exact = ["train", "--exact", "--value-maps", "goto_B", "--layout", str(layout_file)]
    assert main([*exact, "--out", str(out)]) == 0
    capsys.readouterr()
    other = tmp_path / "rooms.txt"
    other.write_text(ROOMS_15X10)
    assert main(["value-maps", "show", str(out / "goto_B-exact.npz"), "--layout", str(other)]) == 2
    err = capsys.readouterr().err
    assert "made for layout 'tiny'" in err and err.count("\n") == 1
    (out / "goto_B-exact.npz").write_bytes(b"PK\x03\x04broken")
    assert main(["value-maps", "show", str(out / "goto_B-exact.npz")]) == 2
    err = capsys.readouterr().err
    assert "truncated or corrupt" in err and err.count("\n") == 1
    assert main(["value-maps", "show", str(tmp_path / "nothing.npz")]) == 2
    assert capsys.readouterr().err == f"{tmp_path / 'nothing.npz'}: no such value-map file\n"
    assert main(["value-maps", "show", str(out / "goto_b-exact.json")]) == 2
    assert capsys.readouterr().err == (
        f"{out / 'goto_b-exact.npz'}: no such value-map file (did you mean goto_B-exact.npz?)\n"
    )
    exact = ["train", "--exact", "--value-maps", "energy", "--layout", str(layout_file)]
    assert main([*exact, "--out", str(out)]) == 0
    capsys.readouterr()
    (tmp_path / "a-file").write_text("")
    png = tmp_path / "a-file" / "energy.png"
    assert main(["value-maps", "show", str(out / "energy-exact.npz"), "--png", str(png)]) == 2
    err = capsys.readouterr().err
    assert f"{png}: cannot write here" in err and err.count("\n") == 1
