"""One kind of thing per folder (manifest.py): each command refuses, in one line, a folder of
another kind, and value maps of another seed or training mixed into a folder of maps."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.manifest import MANIFEST_FILE, VALUE_MAPS, FolderManifest, write_manifest
from tests.agent.conftest import LANE
from tests.cli.conftest import contents, train
from tests.hostile import refused
from tests.learning.conftest import TINY_5X5

FOLDERS = "folders"
"""The tally's name of these tries."""


@pytest.fixture(scope="module")
def maps(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The tiny layout and its value maps of seed 4 (3000 iterations, two snapshots)."""
    folder = tmp_path_factory.mktemp("maps")
    layout_file = folder / "tiny.txt"
    layout_file.write_text(TINY_5X5)
    assert train(layout_file, folder / "maps") == 0
    return layout_file, folder / "maps"


@pytest.fixture
def copy(maps: tuple[Path, Path], tmp_path: Path) -> Path:
    out = tmp_path / "maps"
    shutil.copytree(maps[1], out)
    return out


def test_a_folder_of_value_maps_says_its_seed_layout_and_training(copy: Path) -> None:
    manifest = json.loads((copy / MANIFEST_FILE).read_text("utf-8"))
    assert manifest["kind"] == VALUE_MAPS and manifest["files"] == {}
    origin = manifest["value_maps"]
    assert (origin["layout"], origin["seed"]) == ("tiny", 4)
    assert "iterations" not in origin["training"] and origin["training"]["alpha"] == 0.1


def test_maps_of_another_seed_are_refused_and_the_folder_is_left_alone(
    maps: tuple[Path, Path], copy: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    before = contents(copy)
    argv = ["train", "--layout", str(maps[0]), "--iterations", "3000", "--out", str(copy)]
    err = refused([*argv, "--seed", "1", "--value-maps", "goto_B"], capsys, FOLDERS)
    assert err == (
        f"{copy}: holds value maps trained with seed 4; --seed 1 would mix two seeds in one"
        " folder: write them to another --out"
    )
    assert {k: v for k, v in contents(copy).items() if k != ".attentional.lock"} == {
        k: v for k, v in before.items() if k != ".attentional.lock"
    }
    # The same seed, another level: the folder takes it; exact maps (no seed) too.
    assert main([*argv[:3], "--iterations", "4000", "--seed", "4", "--out", str(copy)]) == 0
    assert main(["train", "--layout", str(maps[0]), "--exact", "--out", str(copy)]) == 0


def test_maps_of_other_training_settings_are_refused(
    maps: tuple[Path, Path], copy: Path, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    config = tmp_path / "alpha.toml"
    config.write_text("[training]\nalpha = 0.5\n")
    argv = ["train", "--layout", str(maps[0]), "--seed", "4", "--out", str(copy)]
    err = refused([*argv, "--config", str(config), "--iterations", "100"], capsys, FOLDERS)
    assert err == (
        f"{copy}: holds value maps trained with training.alpha = 0.1, this run has 0.5:"
        " write them to another --out"
    )


def test_a_folder_of_maps_written_before_manifests_is_known_by_its_sidecars(
    maps: tuple[Path, Path], copy: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (copy / MANIFEST_FILE).unlink()
    argv = ["train", "--layout", str(maps[0]), "--iterations", "100", "--out", str(copy)]
    err = refused([*argv, "--seed", "2"], capsys, FOLDERS)
    assert "holds value maps trained with seed 4; --seed 2 would mix two seeds" in err
    assert main([*argv, "--seed", "4"]) == 0  # the same seed: taken, and the manifest written
    assert json.loads((copy / MANIFEST_FILE).read_text("utf-8"))["value_maps"]["seed"] == 4


def test_maps_of_two_seeds_left_by_an_older_version_are_refused_where_they_are_used(
    maps: tuple[Path, Path], copy: Path, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    (copy / MANIFEST_FILE).unlink()
    other = tmp_path / "other"
    assert main(["train", "--layout", str(maps[0]), "--iterations", "3000", "--seed", "9",
                 "--value-maps", "goto_B", "--out", str(other)]) == 0  # fmt: skip
    for suffix in (".npz", ".json"):
        shutil.copy(other / f"goto_B-3000{suffix}", copy / f"goto_B-3000{suffix}")
    simulate = ["simulate", "--value-maps", str(copy), "--layout", str(maps[0])]
    err = refused([*simulate, "--out", str(tmp_path / "run")], capsys, FOLDERS)
    assert err.startswith(f"{copy}: its value maps at level 3000 are of two seeds (")
    err = refused(["train", "--layout", str(maps[0]), "--out", str(copy)], capsys, FOLDERS)
    assert "holds value maps of several seeds, 4 (" in err


def test_results_are_never_written_into_a_folder_of_value_maps(
    maps: tuple[Path, Path], copy: Path, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    before = contents(copy)
    fig3 = ["experiment", "fig3", "--simulations", "1", "--iterations", "100", "--out", str(copy)]
    expected = f"{copy}: holds value maps (attentional train); use another --out"
    assert refused(fig3, capsys, FOLDERS) == expected
    sweep = tmp_path / "grid.toml"
    sweep.write_text('[sweep]\n"agent.decay" = [0.1]\n')
    assert refused(["sweep", str(sweep), "--out", str(copy)], capsys, FOLDERS) == expected
    simulate = ["simulate", "--value-maps", str(copy), "--layout", str(maps[0])]
    assert refused([*simulate, "--out", str(copy)], capsys, FOLDERS) == expected
    assert contents(copy) == before
    (copy / MANIFEST_FILE).unlink()  # a folder of maps of an older version: known by its files
    legacy = f"{copy}: holds value maps (attentional train), not results; use another --out"
    assert refused(fig3, capsys, FOLDERS) == legacy


@pytest.mark.parametrize(
    ("kind", "named"),
    [
        ("sweep", "the results of `attentional sweep`"),
        ("fig3", "the results of `attentional experiment fig3`"),
        ("simulate", "the results of `attentional simulate`"),
    ],
)
def test_value_maps_are_never_written_into_a_results_folder(
    kind: str, named: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "results"
    out.mkdir()
    write_manifest(out, FolderManifest(kind=kind, files={"summary.json": "0" * 64}))
    layout = tmp_path / "tiny.txt"
    layout.write_text(TINY_5X5)
    err = refused(["train", "--layout", str(layout), "--out", str(out)], capsys, FOLDERS)
    assert err == f"{out}: holds {named}; write the value maps to another --out"
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST_FILE, ".attentional.lock"]


def test_a_results_folder_of_an_older_version_is_known_by_its_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "results"
    out.mkdir()
    (out / "provenance.json").write_text("{}")
    layout = tmp_path / "tiny.txt"
    layout.write_text(TINY_5X5)
    err = refused(["train", "--layout", str(layout), "--out", str(out)], capsys, FOLDERS)
    assert err == f"{out}: holds the results of a run; write the value maps to another --out"


def test_simulate_keeps_an_earlier_session_unless_forced(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    layout = tmp_path / "lane.txt"
    layout.write_text(LANE)
    assert main(["train", "--exact", "--layout", str(layout), "--out", str(tmp_path / "m")]) == 0
    argv = ["simulate", "--value-maps", str(tmp_path / "m"), "--layout", str(layout)]
    argv += ["--out", str(tmp_path / "run"), "--no-html", "--no-plots"]
    assert main([*argv, "--set", "world.max_steps=50"]) == 0
    before = contents(tmp_path / "run")
    err = refused([*argv, "--seed", "3"], capsys, FOLDERS)
    assert err == (
        f"{tmp_path / 'run'}: holds an earlier session; pass --force to replace it,"
        " or use another --out"
    )
    assert contents(tmp_path / "run") == before
    assert main([*argv, "--seed", "3", "--set", "world.max_steps=50", "--force"]) == 0
