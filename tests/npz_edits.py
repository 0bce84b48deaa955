"""One edit of a valid ``.npz`` file of the project, drawn by hypothesis: the hostile user's.

An edit changes one array of a file (its dtype, its shape, one value), removes
one, adds one that no file of its kind has, or replaces one by a header that
claims a huge array over a few bytes. :func:`write_edited` writes the edited
arrays as numpy would (stored or compressed), the huge claim as raw bytes.
"""

from __future__ import annotations

import io
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import strategies as st

DTYPES = (
    "<f8", "<f4", "<f2", "<i4", "<i2", "|i1", "<u8", "<u4", "|b1", "<U3", "<c16",
    "<M8[s]", ">i8", ">f8",
)  # fmt: skip
"""What an array may be turned into: floats, integers, unsigned, bools, strings, complex,
datetimes, another byte order."""

VALUES = (-(2**31) - 1, -2, -1, 0, 1, 7, 255, 10**6, 2**31, 2**40, 2**63 - 1)
FLOATS = (float("nan"), float("inf"), -float("inf"), 1.7e308, -1.7e308, 0.5, -0.0)


@dataclass(frozen=True)
class Edit:
    """One change: ``kind`` in drop, extra, dtype, shape, value, huge; its target and detail."""

    kind: str
    name: str
    detail: Any = None

    def __str__(self) -> str:
        return f"{self.kind} {self.name} {self.detail!r}"


def edits(names: list[str]) -> st.SearchStrategy[Edit]:
    """Every kind of edit of one of ``names`` (the valid file's arrays)."""
    name = st.sampled_from(sorted(names))
    return st.one_of(
        st.builds(Edit, st.just("drop"), name),
        st.builds(Edit, st.just("extra"), st.sampled_from(["extra", "q2", "position_x"])),
        st.builds(Edit, st.just("dtype"), name, st.sampled_from(DTYPES)),
        st.builds(
            Edit,
            st.just("shape"),
            name,
            st.sampled_from(["scalar", "add axis", "drop axis", "cut", "double", "transpose"]),
        ),
        st.builds(
            Edit,
            st.just("value"),
            name,
            st.tuples(st.integers(0, 10**6), st.sampled_from(VALUES + FLOATS)),
        ),
        st.builds(
            Edit, st.just("huge"), name, st.sampled_from([(10**12,), (10**6, 10**6), (2**62,)])
        ),
    )


def edited(arrays: dict[str, np.ndarray], edit: Edit) -> dict[str, Any]:
    """The arrays after ``edit`` (a huge claim stays a marker for :func:`write_edited`)."""
    out: dict[str, Any] = {key: np.array(value) for key, value in arrays.items()}
    array = out.get(edit.name)
    if edit.kind == "drop":
        out.pop(edit.name)
    elif edit.kind == "extra":
        out[edit.name] = np.zeros(3)
    elif edit.kind == "dtype":
        with np.errstate(all="ignore"):
            try:
                out[edit.name] = array.astype(edit.detail)
            except (ValueError, TypeError, OverflowError):
                out[edit.name] = np.zeros(array.shape, dtype=edit.detail)
    elif edit.kind == "shape":
        out[edit.name] = _reshaped(array, edit.detail)
    elif edit.kind == "value":
        out[edit.name] = _with_value(array, *edit.detail)
    elif edit.kind == "huge":
        out[edit.name] = ("huge", edit.detail, array.dtype.str)
    return out


def _reshaped(array: np.ndarray, how: str) -> np.ndarray:
    if how == "scalar":
        return np.array(array.reshape(-1)[0] if array.size else 0, dtype=array.dtype)
    if how == "add axis":
        return array[..., None]
    if how == "drop axis":
        return array[..., 0] if array.ndim and array.shape[-1] else array.reshape(-1)
    if how == "cut":
        return array[:-1] if array.ndim else array
    if how == "double":
        return np.concatenate([array, array]) if array.ndim else array
    return array.T.copy()


def _with_value(array: np.ndarray, where: int, value: Any) -> np.ndarray:
    if array.size == 0 or array.dtype.kind in "US":
        return array
    changed = array.astype(np.float64 if isinstance(value, float) else array.dtype, copy=True)
    try:
        with np.errstate(all="ignore"):
            if changed.dtype.kind in "iub" and not isinstance(value, float):
                info = np.iinfo(np.int64)
                if not info.min <= value <= info.max:
                    changed = changed.astype(np.float64)
                elif changed.dtype.kind != "b":
                    changed = changed.astype(np.int64)
            changed.reshape(-1)[where % changed.size] = value
    except (OverflowError, ValueError):
        return array
    return changed


def write_edited(path: Path, arrays: dict[str, Any], compressed: bool) -> None:
    """Write the arrays as an ``.npz``; a huge claim as a header over 16 bytes."""
    mode = zipfile.ZIP_DEFLATED if compressed else zipfile.ZIP_STORED
    with zipfile.ZipFile(path, "w", mode) as archive:
        for name, value in arrays.items():
            stream = io.BytesIO()
            if isinstance(value, tuple):
                _, shape, descr = value
                header = {"descr": descr, "fortran_order": False, "shape": shape}
                np.lib.format.write_array_header_1_0(stream, header)
                stream.write(bytes(16))
            else:
                np.lib.format.write_array(stream, np.asanyarray(value), allow_pickle=False)
            archive.writestr(f"{name}.npy", stream.getvalue())
