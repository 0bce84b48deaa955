"""Reading a user's ``.npz`` (a session trace): sizes checked before anything is allocated."""

from __future__ import annotations

import os
import re
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from attentional.cli import main
from attentional.errors import InputError
from attentional.inputs import read_npz
from tests.hostile import refused


def _npy_header(shape: tuple[int, ...], descr: str = "<f8") -> bytes:
    header = f"{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}".encode()
    header += b" " * (118 - len(header)) + b"\n"
    return b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header


def test_it_reads_what_numpy_writes(tmp_path: Path) -> None:
    arrays = {
        "format": np.array(2),
        "goal_ids": np.array(["transport", "goto_A"]),
        "energy": np.arange(7, dtype=np.int64),
        "priority": np.linspace(0, 1, 12).reshape(4, 3),
        "fortran": np.asfortranarray(np.arange(6.0).reshape(2, 3)),
        "empty": np.zeros((0, 2), dtype=np.int64),
    }
    for save in (np.savez, np.savez_compressed):
        path = tmp_path / f"{save.__name__}.npz"
        save(path, **arrays)
        loaded = read_npz(path, "trace")
        assert list(loaded) == list(arrays)
        for key, array in arrays.items():
            assert loaded[key].dtype == array.dtype and loaded[key].shape == array.shape
            np.testing.assert_array_equal(loaded[key], array)
            assert loaded[key].flags.writeable


def test_a_header_claiming_a_huge_array_is_refused_before_it_is_allocated(tmp_path: Path) -> None:
    # 10^12 x 9 float64 is 72 TB: numpy alone tried to allocate it (a traceback).
    path = tmp_path / "huge.npz"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("format.npy", _npy_header((10**12, 9)) + bytes(64))
    with pytest.raises(InputError, match=r"format\.npy claims shape \(1000000000000, 9\), but"):
        read_npz(path, "trace")


def test_an_array_cut_short_or_longer_than_its_header_is_refused(tmp_path: Path) -> None:
    for size, name in ((7 * 8, "short"), (9 * 8, "long")):
        path = tmp_path / f"{name}.npz"
        with zipfile.ZipFile(path, "w") as archive:
            archive.writestr("energy.npy", _npy_header((8,)) + bytes(size))
        with pytest.raises(InputError, match=f"energy.npy claims shape \\(8,\\), but holds {size}"):
            read_npz(path, "trace")


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: p.write_bytes(b"\x93NUMPY" + bytes(100)), "not an .npz archive"),
        (lambda p: p.write_bytes(b"PK\x03\x04" + bytes(100)), "not a readable trace: "),
        (lambda p: p.write_bytes(os.urandom(300)), "not an .npz archive"),
        (
            lambda p: np.savez(p, goal_ids=np.array([{"a": 1}], dtype=object)),
            "goal_ids.npy holds objects (pickles are refused)",
        ),
        (lambda p: p.mkdir(), "cannot read the trace: a folder, not a regular file"),
        (lambda p: os.mkfifo(p), "cannot read the trace: not a regular file"),
    ],
    ids=["npy", "zip-junk", "random", "objects", "folder", "fifo"],
)
def test_bad_files_are_one_line(
    tmp_path: Path, make: Callable[[Path], object], message: str
) -> None:
    path = tmp_path / "t.npz"
    make(path)
    with pytest.raises(InputError, match=re.escape(message)) as raised:
        read_npz(path, "trace")
    assert "\n" not in str(raised.value) and len(str(raised.value)) < 200


def test_replay_of_a_pipe_is_refused_and_does_not_wait_for_a_writer(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Opening a FIFO for reading blocks until someone writes: the replay hung for good.
    fifo = tmp_path / "trace.npz"
    os.mkfifo(fifo)
    err = refused(["replay", str(fifo), "--html", str(tmp_path / "r.html")], capsys)
    assert err == f"{fifo}: cannot read the trace: not a regular file"
    assert not (tmp_path / "r.html").exists()


def test_replay_of_a_trace_claiming_a_huge_array_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "trace.npz"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("position.npy", _npy_header((10**9, 2), "<i8") + bytes(16))
    err = refused(["replay", str(path), "--html", str(tmp_path / "r.html")], capsys)
    assert err.startswith(f"{path}: not a readable trace: position.npy claims shape")
    assert main(["replay", str(tmp_path / "none.npz"), "--html", str(tmp_path / "r.html")]) == 2
