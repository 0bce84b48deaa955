"""Outputs that cannot be written are bad input too: one line, status 2, no traceback."""

from pathlib import Path

import pytest

from attentional.cli import main


@pytest.mark.parametrize(
    "args",
    [
        ["experiment", "fig3", "--simulations", "1", "--iterations", "100", "--out", "{file}"],
        ["experiment", "forward-models", "--simulations", "1", "--iterations", "100",
         "--out", "{file}"],
        ["world", "show", "--png", "{file}/x.png"],
    ],
    ids=["fig3", "forward-models", "world-show"],
)
def test_an_output_path_under_a_file_is_one_line_and_status_2(
    args: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "afile"
    blocker.write_text("keep me\n", encoding="utf-8")
    capsys.readouterr()
    status = main([arg.replace("{file}", str(blocker)) for arg in args])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and err.startswith(str(blocker))
    assert "Traceback" not in err
    assert blocker.read_text(encoding="utf-8") == "keep me\n"
