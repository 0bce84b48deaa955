"""Reading the project's ``.npz`` files: every array's header checked before anything is read.

A file kind the project writes and reads back as ``.npz`` (a session trace, a
value map, a PPO policy) is declared once as an :class:`NpzKind`: the arrays
it holds (:class:`ArraySpec`: what kind of number, the shape as named
dimensions such as ``("steps", 2)`` or ``("rows", "cols")``, the range of the
values), the largest each dimension can honestly be, and the most bytes its
arrays may take. :func:`read_npz` reads every member's ``.npy`` header from the
zip archive first (``numpy.lib.format.read_magic`` and
``read_array_header_*``: shape and dtype, without the data), checks them all
against the kind, and only then allocates and reads; the values' ranges are
checked last. Every fault is one :class:`~attentional.errors.InputError`
naming the file and the array.
"""

from __future__ import annotations

import errno
import io
import math
import os
import re
import stat
import tokenize
import zipfile
import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from attentional.errors import InputError, shortened

MAX_NPZ_ARRAY_BYTES = 16 << 30
"""The most bytes the arrays of an ``.npz`` of no declared kind may hold in all."""

MEMORY_SHARE = 0.5
"""The share of the memory available now that one file's arrays, or one run's tables,
may take: the machine is shared with other work (SPEC 2, [ours])."""

NPZ_ERRORS = (
    ValueError,
    zipfile.BadZipFile,
    zlib.error,
    EOFError,
    OSError,
    KeyError,
    RecursionError,
    MemoryError,
    SyntaxError,
    tokenize.TokenError,
)
"""What reading a damaged archive raises (numpy parses an ``.npy`` header with ``ast``)."""

NumberKind = Literal["int", "bool", "float", "str"]
Bound = int | float | str
"""A value bound: a number, or a dimension's name (the values stay below that dimension)."""

_DTYPE_KINDS: dict[str, str] = {"int": "iu", "bool": "b", "float": "f", "str": "U"}
_STORED: dict[str, type[np.generic]] = {"int": np.int64, "bool": np.bool_, "float": np.float64}


@dataclass(frozen=True)
class Free:
    """A dimension of one array only, at most ``most`` long (not shared with other arrays)."""

    most: int


Dim = int | str | Free
"""A dimension of an :class:`ArraySpec`: its exact length, a named one, or a :class:`Free` one."""


@dataclass(frozen=True)
class ArraySpec:
    """One array of a file kind.

    Attributes:
        number: ``"int"`` (any integer dtype, read as int64), ``"bool"``, ``"float"`` (read as
            float64, finite) or ``"str"`` (fixed-width unicode).
        shape: Its dimensions; a named one (``"steps"``) has one length across the file.
        low: The least value allowed (inclusive), a number or a dimension's name.
        high: The values stay below it (exclusive): a number or a dimension's name; a tuple
            gives one bound per column of the last axis (``("rows", "cols")`` for positions).
        group: Arrays of one group are all there or all absent (the optional parts of a file).
        required: Whether a file without it (and without its group) is refused.
        max_chars: The longest string of a ``"str"`` array.
    """

    number: NumberKind
    shape: tuple[Dim, ...] = ()
    low: Bound | None = None
    high: Bound | tuple[Bound, ...] | None = None
    group: str | None = None
    required: bool = True
    max_chars: int = 200


@dataclass(frozen=True)
class NpzKind:
    """A kind of ``.npz`` file: its arrays, its dimensions' bounds and its memory cap.

    Attributes:
        what: Its name in messages (``"trace"``).
        arrays: Its arrays by name.
        dims: The largest each named dimension may be; ``min_dims`` the least (0 unless said).
        min_dims: The least each named dimension may be.
        patterns: Arrays named by a pattern (a policy's layers), each with its spec.
        max_bytes: The most its arrays may take in all, as their headers declare them.
        stored: Its arrays are stored uncompressed (written with ``np.savez``): the
            bytes declared then cannot exceed the file's.
        version: The scalar array naming the file's format, and the format read: a file of
            another format is refused first, with ``redo`` (how to make it again).
        redo: What to do about a file of another format (``"simulate again"``).
    """

    what: str
    arrays: Mapping[str, ArraySpec] = field(default_factory=dict)
    dims: Mapping[str, int] = field(default_factory=dict)
    min_dims: Mapping[str, int] = field(default_factory=dict)
    patterns: tuple[tuple[str, ArraySpec], ...] = ()
    max_bytes: int = MAX_NPZ_ARRAY_BYTES
    stored: bool = False
    version: tuple[str, int] | None = None
    redo: str = ""

    def spec_of(self, name: str) -> ArraySpec | None:
        """The spec of an array of this name (declared or by pattern), or None."""
        if name in self.arrays:
            return self.arrays[name]
        for pattern, spec in self.patterns:
            if re.fullmatch(pattern, name):
                return spec
        return None


@dataclass(frozen=True)
class _Header:
    name: str
    shape: tuple[int, ...]
    fortran_order: bool
    dtype: np.dtype[Any]
    offset: int

    @property
    def nbytes(self) -> int:
        return math.prod(self.shape) * self.dtype.itemsize


def read_npz(
    source: str | Path,
    what: str,
    kind: NpzKind | None = None,
    data: bytes | None = None,
    dims: Mapping[str, int] | None = None,
) -> dict[str, np.ndarray]:
    """The arrays of a project ``.npz``, every header checked before any array is read.

    Refuses what is not a regular file (a pipe would block the read, a device never
    end), not a zip archive, an array of objects (pickles are never loaded), an
    array whose header claims another size than its member holds, and a total above
    the kind's cap or above :data:`MEMORY_SHARE` of the memory available. With a
    ``kind``, also every array it does not declare, a missing one, another dtype, a
    shape that does not fit, a dimension beyond its bound and a value out of range.

    Args:
        source: The file (named in errors).
        what: What it is, for messages (``"trace"``).
        kind: Its declared contents; None reads any plain arrays.
        data: The file's bytes, read already (``source`` then only names it).
        dims: Dimensions known before reading (a value map's rows from its sidecar).

    Raises:
        FileNotFoundError: If it does not exist (the caller says what is missing).
        InputError: For anything else: ``FILE: not a readable WHAT (...)`` and the like.
    """
    path = Path(source)
    kind = kind if kind is not None else NpzKind(what)
    try:
        if data is not None:
            return _read_archive(path, io.BytesIO(data), len(data), kind, dict(dims or {}))
        size = _regular_size(path, what)
        with open(str(path), "rb") as handle:
            return _read_archive(path, handle, size, kind, dict(dims or {}))
    except (InputError, FileNotFoundError):
        raise
    except NPZ_ERRORS as error:
        reason = shortened(str(error).splitlines()[0] if str(error) else type(error).__name__)
        raise InputError(path, f"not a readable {what}: {reason}") from None


def _regular_size(path: Path, what: str) -> int:
    name = str(path)
    if "\0" in name:  # the message escapes it: one printable line
        raise InputError(path, f"the {what} file's path holds a NUL byte")
    try:
        status = os.stat(name)
    except FileNotFoundError:
        raise
    except OSError as error:
        loop = error.errno == errno.ELOOP
        why = "a symbolic link loop" if loop else (error.strerror or str(error))
        raise InputError(path, f"cannot read the {what}: {why}") from None
    if not stat.S_ISREG(status.st_mode):
        folder = "a folder, " if stat.S_ISDIR(status.st_mode) else ""
        raise InputError(path, f"cannot read the {what}: {folder}not a regular file")
    return status.st_size


def _read_archive(
    path: Path, handle: Any, size: int, kind: NpzKind, dims: dict[str, int]
) -> dict[str, np.ndarray]:
    what = kind.what
    if handle.read(4) != b"PK\x03\x04":
        raise InputError(path, f"not a readable {what}: not an .npz archive")
    handle.seek(0)
    with zipfile.ZipFile(handle) as archive:
        members = archive.infolist()
        if sum(member.file_size for member in members) > MAX_NPZ_ARRAY_BYTES:
            raise InputError(path, f"not a readable {what}: its arrays claim more than 16 GiB")
        headers = []
        for member in members:
            if kind.stored and member.compress_type != zipfile.ZIP_STORED:
                raise InputError(
                    path,
                    f"not a readable {what}: {member.filename} is compressed (never written so)",
                )
            with archive.open(member) as stream:
                headers.append(_header_of(path, what, stream, member))
        if kind.version is not None:
            _check_version(path, kind, archive, members, headers)
        _check_headers(path, kind, headers, dims, size)
        arrays = {}
        for member, header in zip(members, headers, strict=True):
            with archive.open(member) as stream:
                stream.read(header.offset)
                arrays[header.name] = _body_of(path, what, stream, header)
    if kind.arrays or kind.patterns:
        return _checked_values(path, kind, arrays, dims)
    return arrays


def npy_header(stream: Any) -> tuple[tuple[int, ...], bool, np.dtype[Any]] | None:
    """An ``.npy`` stream's header, read without its data: shape, Fortran order, dtype.

    None for a format version numpy's readers do not know (the stream is then past
    its magic string). A dtype that holds objects is returned as it is: refuse it.
    """
    version = np.lib.format.read_magic(stream)
    if version == (1, 0):
        shape, fortran_order, dtype = np.lib.format.read_array_header_1_0(stream)
    elif version in ((2, 0), (3, 0)):
        shape, fortran_order, dtype = np.lib.format.read_array_header_2_0(stream)
    else:
        return None
    return tuple(shape), bool(fortran_order), dtype


def _header_of(path: Path, what: str, stream: Any, member: zipfile.ZipInfo) -> _Header:
    """One member's ``.npy`` header, checked against the member's size."""
    found = npy_header(stream)
    if found is None:
        raise InputError(path, f"not a readable {what}: an .npy format version numpy cannot read")
    shape, fortran_order, dtype = found
    if dtype.hasobject:
        raise InputError(
            path, f"not a readable {what}: {member.filename} holds objects (pickles are refused)"
        )
    header = _Header(
        member.filename.removesuffix(".npy"), tuple(shape), fortran_order, dtype, stream.tell()
    )
    if header.nbytes != member.file_size - header.offset:
        raise InputError(
            path,
            f"not a readable {what}: {member.filename} claims shape {shortened(str(shape))},"
            f" but holds {member.file_size - header.offset} bytes",
        )
    return header


def _check_version(
    path: Path,
    kind: NpzKind,
    archive: zipfile.ZipFile,
    members: list[zipfile.ZipInfo],
    headers: list[_Header],
) -> None:
    """Refuse a file of another format before its other arrays are looked at."""
    assert kind.version is not None
    name = kind.version[0]
    found: object = None
    for member, header in zip(members, headers, strict=True):
        if header.name != name:
            continue
        if header.shape != () or header.dtype.kind not in "iu":
            found = "unknown"
            break
        with archive.open(member) as stream:
            stream.read(header.offset)
            found = int(_body_of(path, kind.what, stream, header))
        break
    _refuse_version(path, kind, found)


def _refuse_version(path: Path, kind: NpzKind, found: object) -> None:
    assert kind.version is not None
    name, wanted = kind.version
    if found is None:
        raise InputError(
            path,
            f"not a {kind.what} of format {wanted}: no {name!r} array"
            f" (an older {kind.what}? {kind.redo})",
        )
    if found != wanted:
        raise InputError(
            path,
            f"a {kind.what} of format {shortened(str(found))}; this version reads format"
            f" {wanted} ({kind.redo})",
        )


def check_arrays(
    source: str | Path,
    kind: NpzKind,
    arrays: Mapping[str, np.ndarray],
    dims: Mapping[str, int] | None = None,
) -> dict[str, np.ndarray]:
    """Arrays already in memory checked as :func:`read_npz` checks a file of ``kind``.

    Returns:
        The arrays as they are read (integers as int64, floats as float64).

    Raises:
        InputError: Naming ``source`` and the first array that is wrong.
    """
    path = Path(source)
    headers = []
    for name, array in arrays.items():
        dtype = np.asarray(array).dtype
        if dtype.hasobject:
            raise InputError(path, f"not a readable {kind.what}: {name} holds objects")
        headers.append(_Header(name, tuple(np.shape(array)), False, dtype, 0))
    if kind.version is not None:
        name, _ = kind.version
        value = np.asarray(arrays[name]) if name in arrays else None
        found: object = None
        if value is not None:
            is_count = value.shape == () and value.dtype.kind in "iu"
            found = int(value) if is_count else "unknown"
        _refuse_version(path, kind, found)
    known = dict(dims or {})
    _check_headers(path, kind, headers, known, None)
    return _checked_values(path, kind, {n: np.asarray(a) for n, a in arrays.items()}, known)


def _body_of(path: Path, what: str, stream: Any, header: _Header) -> np.ndarray:
    array = np.empty(math.prod(header.shape), dtype=header.dtype)
    buffer, done = array.view(np.uint8).data, 0
    while done < len(buffer):
        got = stream.readinto(buffer[done:])
        if not got:
            raise InputError(path, f"not a readable {what}: {header.name}.npy is cut short")
        done += got
    return array.reshape(header.shape, order="F" if header.fortran_order else "C")


def _check_headers(
    path: Path, kind: NpzKind, headers: list[_Header], dims: dict[str, int], size: int | None
) -> None:
    """Names, dtypes, shapes and the total bytes, before anything is allocated."""
    what = kind.what

    def fail(message: str) -> None:
        raise InputError(path, f"not a readable {what}: {message}")

    declared = bool(kind.arrays or kind.patterns)
    names = [header.name for header in headers]
    for header in headers:
        spec = kind.spec_of(header.name)
        if spec is None:
            if declared:
                fail(f"holds an array {shortened(repr(header.name))} that no {what} has")
            continue
        _check_dtype(header, spec, fail)
        _check_shape(header, spec, kind, dims, fail)
    if declared:
        _check_presence(kind, names, fail)
    total = sum(header.nbytes for header in headers)
    if total > kind.max_bytes:
        fail(
            f"its arrays declare {_size(total)}, more than a {what} can hold"
            f" ({_size(kind.max_bytes)})"
        )
    if size is None:  # arrays in memory already
        return
    if kind.stored and total > size:
        fail(f"its arrays declare {_size(total)}, more than the file's {_size(size)}")
    allowed = int(available_memory() * MEMORY_SHARE)
    if total > allowed:
        fail(
            f"its arrays declare {_size(total)}, more than half of the memory available"
            f" ({_size(allowed)})"
        )


def _check_dtype(header: _Header, spec: ArraySpec, fail: Any) -> None:
    dtype = header.dtype
    if dtype.kind not in _DTYPE_KINDS[spec.number] or (dtype.itemsize > 8 and spec.number != "str"):
        fail(f"{header.name} is of dtype {shortened(str(dtype))}, not {spec.number}")
    if spec.number == "str" and dtype.itemsize > 4 * spec.max_chars:
        fail(f"{header.name} holds strings longer than {spec.max_chars} characters")


def _check_shape(
    header: _Header, spec: ArraySpec, kind: NpzKind, dims: dict[str, int], fail: Any
) -> None:
    shape, name = header.shape, header.name
    if len(shape) != len(spec.shape):
        fail(f"{name} has shape {shortened(str(shape))}, expected {_shown_shape(spec.shape)}")
    for length, dim in zip(shape, spec.shape, strict=True):
        if isinstance(dim, int) and length != dim:
            fail(f"{name} has shape {shortened(str(shape))}, expected {_shown_shape(spec.shape)}")
        elif isinstance(dim, Free) and length > dim.most:
            fail(f"{name} has a side of {length}, more than {dim.most}")
        elif isinstance(dim, str):
            if dim in dims and dims[dim] != length:
                fail(
                    f"{name} has shape {shortened(str(shape))}, expected"
                    f" {_shown_shape(spec.shape)} with {dim} = {dims[dim]}"
                )
            most, least = kind.dims.get(dim), kind.min_dims.get(dim, 0)
            if most is not None and length > most:
                fail(f"{name} has {length} {dim}, more than {most}")
            if length < least:
                fail(f"{name} has {length} {dim}, fewer than {least}")
            dims[dim] = length


def _check_presence(kind: NpzKind, names: list[str], fail: Any) -> None:
    groups: dict[str, list[str]] = {}
    for name, spec in kind.arrays.items():
        if spec.group is not None:
            groups.setdefault(spec.group, []).append(name)
    present = set(names)
    for members in groups.values():
        there = [name for name in members if name in present]
        if there and len(there) < len(members):
            fail(f"missing {', '.join(name for name in members if name not in present)}")
    missing = [
        name
        for name, spec in kind.arrays.items()
        if spec.required
        and name not in present
        and not (spec.group is not None and not any(n in present for n in groups[spec.group]))
    ]
    if missing:
        more = f" and {len(missing) - 3} more" if len(missing) > 4 else ""
        fail(f"missing {', '.join(missing[:3] if more else missing)}{more}")


def _checked_values(
    path: Path, kind: NpzKind, arrays: dict[str, np.ndarray], dims: dict[str, int]
) -> dict[str, np.ndarray]:
    """Each array as the type it is read as, its values checked against their range."""
    out = {}
    for name, array in arrays.items():
        spec = kind.spec_of(name)
        assert spec is not None  # every name was checked against the kind
        if spec.number == "str":
            out[name] = array
            continue
        if spec.number == "float" and not np.all(np.isfinite(array)):
            raise InputError(path, f"not a readable {kind.what}: {name} holds values not finite")
        if (
            spec.number == "int"
            and array.dtype.kind == "u"
            and array.size
            and int(array.max()) > 2**63 - 1
        ):
            raise InputError(
                path, f"not a readable {kind.what}: {name} holds values beyond 64 bits"
            )
        values = array
        if array.dtype.kind == "u" or not array.dtype.isnative:
            values = array.astype(_STORED[spec.number])  # the range is checked on int64
        _check_range(path, kind.what, name, values, spec, dims)
        out[name] = values
    return out


def _check_range(
    path: Path, what: str, name: str, values: np.ndarray, spec: ArraySpec, dims: dict[str, int]
) -> None:
    """Every value in ``[low, high)``; one message naming the array, a value and the range."""
    if values.size == 0 or (spec.low is None and spec.high is None):
        return
    highs = spec.high if isinstance(spec.high, tuple) else (spec.high,)
    for column, high in enumerate(highs):
        part = values[..., column] if isinstance(spec.high, tuple) else values
        if part.size == 0:
            continue
        low = None if spec.low is None else _bound(spec.low, dims)
        limit = None if high is None else _bound(high, dims)
        wrong = np.zeros(part.shape, dtype=bool)
        if low is not None:
            wrong |= part < low
        if limit is not None:
            wrong |= part >= limit
        if not wrong.any():
            continue
        where = f"{name}[..., {column}]" if isinstance(spec.high, tuple) else name
        value = part[wrong].flat[0].item()
        shown = (
            f"{low if low is not None else '...'} .. {limit - 1 if limit is not None else '...'}"
        )
        of = f" ({high} = {limit})" if isinstance(high, str) else ""
        raise InputError(
            path,
            f"not a readable {what}: {where} holds {shortened(repr(value))}, outside {shown}{of}",
        )


def _bound(bound: Bound, dims: dict[str, int]) -> int | float:
    return dims.get(bound, 0) if isinstance(bound, str) else bound


def _shown_shape(shape: tuple[Dim, ...]) -> str:
    parts = [str(d.most) + " at most" if isinstance(d, Free) else str(d) for d in shape]
    return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"


def _size(count: int) -> str:
    for unit, scale in (("TB", 1 << 40), ("GB", 1 << 30), ("MB", 1 << 20), ("KB", 1 << 10)):
        if count >= scale:
            return f"{count / scale:.1f} {unit}"
    return f"{count} B"


def available_memory() -> int:
    """Bytes of memory this process may still take.

    ``MemAvailable`` of ``/proc/meminfo`` (what the kernel can give without
    swapping), less if a cgroup (v2) limit leaves less; the physical memory
    where neither is readable.
    """
    available = None
    try:
        for line in Path("/proc/meminfo").read_text(encoding="ascii").splitlines():
            if line.startswith("MemAvailable:"):
                available = int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        available = None
    if available is None:
        available = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    cgroup = Path("/sys/fs/cgroup")
    try:
        limit = (cgroup / "memory.max").read_text(encoding="ascii").strip()
        used = (cgroup / "memory.current").read_text(encoding="ascii").strip()
        if limit != "max":
            available = min(available, max(0, int(limit) - int(used)))
    except (OSError, ValueError):
        pass
    return available
