"""Measured road profiles: ERD files (UMTRI) and CSV, read into :class:`Profiles`.

One channel gives :class:`~bvi_nb.roughness.Profiles` (one sample), two channels give
:class:`~bvi_nb.roughness.TrackProfiles` (left, right), usable wherever a sampled profile
is (:func:`bvi_nb.simulate.crossing`, :func:`bvi_nb.iri.iri`, :func:`fit_psd
<bvi_nb.roughness.fit_psd>`). Elevations are converted to m and positions to m.

Slopes of a measured profile
----------------------------
A file holds elevations only. :func:`profiles_from_elevation` takes the slope at each point
as the derivative of the not-a-knot cubic spline through the points
(:class:`scipy.interpolate.CubicSpline`); since :meth:`Profiles.at` interpolates elevation
and slope by cubic Hermite pieces, the profile between points is then exactly that spline
(C2, no kinks). ``f_max`` is set to what the spacing resolves, the Nyquist frequency
``1/(2 dx)`` of the smallest spacing, so the solver's time-step check sees the finest
wavelength the data can hold.

The ERD format
--------------
The ERD file of the Engineering Research Division of UMTRI (Sayers & Karamihas; used by
profilers, RoadRuf, ProVAL and the LTPP database). What we follow, and from where:

* UMTRI's "ERD File Specification" page (its summary, the only part we could read): a text
  header, then data in text or binary form; text data follow the header in the same file,
  binary data are in a second file with the header's name and the extension ``.bin``, in
  the same folder. The header has at least three lines: ``ERDFILEV2.00``, a line that
  describes how the numbers are stored, and ``END``.
* An LTPP profile header (section 06B410, 1997) and two independent readers of it: line 2
  holds seven comma-separated numbers, the **1st the number of channels**, the **2nd the
  number of samples per channel**, the **6th the spacing** of the independent variable;
  optional lines between line 2 and ``END`` are a keyword in the first **8 characters**
  (``TITLE``, ``UNITSNAM``, ``XUNITS``, ``DATE``, ...) and its value, per-channel values
  in 8-character fields (``UNITSNAMmm      mm      mm``); text data are one row per sample
  with the channels separated by white space.

What we could **not** confirm, and therefore do as follows (on reading and writing):

* the meaning of the 3rd, 4th, 5th and 7th numbers of line 2. We write ``-1, 1, 0, ..., -1``
  for text (as in the LTPP header, whose 5th number is 5; we write 0 to say "unused") and
  ``1, 1, 8, ..., -1`` for binary, and read the 5th number of a binary file as the bytes per
  number (4: IEEE single, 8: IEEE double). Whether data are text or binary is decided by
  what is there: numbers after ``END`` are text data; none means binary data in the ``.bin``
  file;
* the byte order and layout of binary data: we read and write little-endian, scan by scan
  (all channels of sample 0, then of sample 1, ...), like the text rows; ``byteorder="big"``
  reads and writes the other order;
* the name of the ``.bin`` file when the header file has an extension: we use the header's
  name with its extension replaced (``road.erd`` -> ``road.bin``), and on reading also
  accept the extension appended (``road.erd.bin``);
* where the profile starts: line 2 gives no start. We read ``x = x0 + i dx`` with ``x0 =
  0``, or ``x0`` from an ``XSTART`` keyword, which we write only when ``x[0] != 0`` (a
  keyword of ours; other readers will see a keyword they do not know);
* the units: elevations in the units of ``UNITSNAM`` and spacing in ``XUNITS`` (else
  ``GENUNITS``), each one of m, mm, cm, um, in, ft; a file without them is refused unless
  ``units=`` / ``x_units=`` say what they are.

:func:`write_erd` writes elevations in m with the shortest decimal form that reads back to
the same double (text) or as IEEE doubles (binary), so a write-read round trip returns the
elevations bitwise. Malformed files are refused with the file and the line.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from .. import validation
from .profiles import Profiles
from .tracks import TrackProfiles

__all__ = ["DEFAULT_TRACK", "LENGTH_UNITS", "profiles_from_elevation", "read_erd",
           "read_profile_csv", "write_erd"]

#: Length units accepted for elevations and positions, with their size in m.
LENGTH_UNITS: dict[str, float] = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6,
                                  "in": 0.0254, "ft": 0.3048}

#: Distance between the wheel tracks given to two-channel files [m] (files do not hold it).
DEFAULT_TRACK = 1.8

_ERD_ID = "ERDFILEV2.00"
_KEY = 8  # width of an ERD keyword and of a per-channel field


def _unit_scale(name: str, unit: object) -> float:
    key = str(unit).strip().lower() if isinstance(unit, str) else None
    if key in ("micron", "microns", "µm"):
        key = "um"
    if key not in LENGTH_UNITS:
        raise ValueError(f"{name} must be one of {list(LENGTH_UNITS)}, got {unit!r}")
    return LENGTH_UNITS[key]


def profiles_from_elevation(x: np.ndarray, elevation: np.ndarray, *,
                            f_max: float | None = None) -> Profiles:
    """Profiles from positions and elevations alone, slopes by the cubic-spline rule.

    Parameters
    ----------
    x : array_like, shape (M,)
        Strictly increasing positions [m], M >= 4.
    elevation : array_like, shape (M,) or (n_samples, M)
        Elevation [m].
    f_max : float, optional
        Highest spatial frequency present [cycle/m]; default the Nyquist frequency
        ``1/(2 dx_min)`` of the smallest spacing.

    Returns
    -------
    Profiles
        ``slope`` is the derivative at the points of the not-a-knot cubic spline through
        them (module docstring), so :meth:`Profiles.at` returns that spline.
    """
    x = np.asarray(x, dtype=float)
    elevation = np.atleast_2d(np.asarray(elevation, dtype=float))
    if x.ndim != 1 or x.size < 4:
        raise ValueError(f"x must be a 1-D array of at least 4 positions [m], got shape "
                         f"{x.shape}")
    if not np.all(np.isfinite(x)) or not np.all(np.diff(x) > 0):
        raise ValueError("x must be finite and strictly increasing [m]")
    if elevation.ndim != 2 or elevation.shape[1] != x.size:
        raise ValueError(f"elevation must have shape (n_samples, {x.size}), got "
                         f"{elevation.shape}")
    if not np.all(np.isfinite(elevation)):
        raise ValueError("elevation must be finite [m]")
    if f_max is None:
        f_max = 0.5 / float(np.min(np.diff(x)))
    slope = CubicSpline(x, elevation, axis=1, bc_type="not-a-knot")(x, 1)
    return Profiles(x, elevation, slope, f_max=validation.positive("f_max", f_max, "cycle/m"))


def _from_channels(x: np.ndarray, columns: np.ndarray, track: float) -> Profiles | TrackProfiles:
    """One channel -> Profiles; two (left, right) -> TrackProfiles."""
    if columns.shape[0] == 1:
        return profiles_from_elevation(x, columns[0])
    left = profiles_from_elevation(x, columns[0])
    right = profiles_from_elevation(x, columns[1])
    return TrackProfiles(left, right, track, "measured")


# ---------------------------------------------------------------- ERD: reading

def _erd_format_line(path: Path, line: str) -> tuple[list[str], int, int, float]:
    """Line 2: the fields, number of channels, samples per channel and spacing."""
    fields = [t.strip() for t in line.split(",")]
    if fields and fields[-1] == "":
        fields = fields[:-1]
    where = f"{path}: line 2"
    if len(fields) < 7:
        raise ValueError(f"{where}: expected 7 comma-separated numbers (channels, samples, "
                         f"..., spacing, ...), got {line.strip()!r}")
    try:
        n_chan, n_rows = int(fields[0]), int(fields[1])
        dx = float(fields[5])
        int(fields[4])
    except ValueError:
        raise ValueError(f"{where}: the numbers of channels, samples and bytes must be "
                         f"integers and the spacing a number, got {line.strip()!r}") from None
    if n_chan < 1 or n_rows < 4 or not np.isfinite(dx) or dx <= 0:
        raise ValueError(f"{where}: need >= 1 channel, >= 4 samples and a spacing > 0, got "
                         f"{n_chan} channels, {n_rows} samples, spacing {fields[5]}")
    return fields, n_chan, n_rows, dx


def _erd_header(path: Path, lines: list[str]) -> tuple[dict, int]:
    """The header's fields and keywords, and the index of the first line after END."""
    if not lines or lines[0].strip() != _ERD_ID:
        first = lines[0].rstrip("\r\n") if lines else ""
        raise ValueError(f"{path}: line 1: not an ERD file (expected {_ERD_ID!r}), got "
                         f"{first[:40]!r}")
    if len(lines) < 3:
        raise ValueError(f"{path}: line {len(lines)}: the header ends before its END line")
    fields, n_chan, n_rows, dx = _erd_format_line(path, lines[1])
    keys: dict[str, str] = {}
    for number, line in enumerate(lines[2:], start=3):
        text = line.rstrip("\r\n")
        if text.strip() == "END":
            return {"fields": fields, "n_chan": n_chan, "n_rows": n_rows, "dx": dx,
                    "keys": keys}, number
        if text.strip():
            keys.setdefault(text[:_KEY].strip().upper(), text[_KEY:])
    raise ValueError(f"{path}: line {len(lines)}: no END line closes the header")


def _channel_units(path: Path, header: dict, units: str | None) -> np.ndarray:
    """Scale to m of each channel's elevations."""
    n_chan = header["n_chan"]
    if units is not None:
        return np.full(n_chan, _unit_scale("units", units))
    text = header["keys"].get("UNITSNAM")
    if text is None:
        raise ValueError(f"{path}: the header has no UNITSNAM line: pass units='m', 'mm', "
                         f"... to say what the elevations are in")
    names = [text[i:i + _KEY].strip() for i in range(0, len(text), _KEY)]
    names = [n for n in names if n] if len(names) != n_chan else names
    if len(names) != n_chan:
        raise ValueError(f"{path}: UNITSNAM gives {len(names)} units for {n_chan} channels")
    try:
        return np.array([_unit_scale(f"{path}: UNITSNAM", n) for n in names])
    except ValueError as err:
        raise ValueError(f"{err}; pass units=... to override") from None


def _x_scale(path: Path, header: dict, x_units: str | None) -> float:
    if x_units is not None:
        return _unit_scale("x_units", x_units)
    for key in ("XUNITS", "GENUNITS"):
        if key in header["keys"]:
            try:
                return _unit_scale(f"{path}: {key}", header["keys"][key].strip())
            except ValueError as err:
                raise ValueError(f"{err}; pass x_units=... to override") from None
    raise ValueError(f"{path}: the header has no XUNITS (or GENUNITS) line: pass "
                     f"x_units='m', 'ft', ... to say what the spacing is in")


def _erd_text_data(path: Path, lines: list[str], start: int, n_chan: int, n_rows: int
                   ) -> np.ndarray:
    """Rows after END: (n_rows, n_chan); refuses short or long rows and counts."""
    data = np.empty((n_rows, n_chan))
    row = 0
    for number, line in enumerate(lines[start:], start=start + 1):
        tokens = line.split()
        if not tokens:
            continue
        if row >= n_rows:
            raise ValueError(f"{path}: line {number}: more data rows than the {n_rows} "
                             f"samples line 2 declares")
        if len(tokens) != n_chan:
            raise ValueError(f"{path}: line {number}: {len(tokens)} values, expected "
                             f"{n_chan} (one per channel, as line 2 declares)")
        try:
            data[row] = [float(t) for t in tokens]
        except ValueError:
            raise ValueError(f"{path}: line {number}: not a row of numbers: "
                             f"{line.strip()[:60]!r}") from None
        row += 1
    if row < n_rows:
        raise ValueError(f"{path}: line {len(lines)}: the data end after {row} of the "
                         f"{n_rows} rows line 2 declares (truncated file)")
    return data


def _bin_paths(path: Path) -> list[Path]:
    return [path.with_suffix(".bin"), path.with_name(path.name + ".bin")]


def _erd_binary_data(path: Path, header: dict, byteorder: str) -> np.ndarray:
    """The ``.bin`` file's numbers: (n_rows, n_chan)."""
    n_chan, n_rows = header["n_chan"], header["n_rows"]
    found = [p for p in _bin_paths(path) if p.is_file()]
    if not found:
        raise ValueError(f"{path}: no data after END and no binary data file "
                         f"{_bin_paths(path)[0].name} beside it")
    size = int(header["fields"][4])
    if size not in (4, 8):
        raise ValueError(f"{path}: line 2: binary data ({found[0].name}), but the 5th "
                         f"number (bytes per number) is {size}; expected 4 or 8")
    data_path = found[0]
    raw = data_path.read_bytes()
    need = n_rows * n_chan * size
    if len(raw) != need:
        what = "truncated" if len(raw) < need else "longer than declared"
        raise ValueError(f"{data_path}: {len(raw)} bytes, but {path} line 2 declares "
                         f"{n_rows} samples x {n_chan} channels x {size} bytes = {need} "
                         f"({what})")
    dtype = np.dtype(f"{'<' if byteorder == 'little' else '>'}f{size}")
    return np.frombuffer(raw, dtype=dtype).astype(float).reshape(n_rows, n_chan)


def _select_channels(path: Path, data: np.ndarray, channels) -> np.ndarray:
    n_chan = data.shape[1]
    if channels is None:
        if n_chan not in (1, 2):
            raise ValueError(f"{path}: line 2: {n_chan} channels; a profile has 1 (one "
                             f"track) or 2 (left, right): pass channels=(i,) or (i, j) "
                             f"(0-based) to choose")
        return data.T
    chosen = tuple(channels) if isinstance(channels, list | tuple) else (channels,)
    if len(chosen) not in (1, 2) or not all(
            isinstance(c, int | np.integer) and not isinstance(c, bool) and 0 <= c < n_chan
            for c in chosen):
        raise ValueError(f"channels must be one or two channel indices in 0..{n_chan - 1} "
                         f"of {path}, got {channels!r}")
    return data[:, list(chosen)].T


def read_erd(path: str | os.PathLike, *, channels=None, track: float = DEFAULT_TRACK,
             units: str | None = None, x_units: str | None = None,
             byteorder: str = "little") -> Profiles | TrackProfiles:
    """Read an ERD profile file (text or binary data; module docstring).

    Parameters
    ----------
    path : str or path-like
        The ERD (header) file.
    channels : int or tuple of int, optional
        0-based channels to take from a file with other than 1 or 2 channels: one gives
        :class:`Profiles`, two (left, right) :class:`TrackProfiles`.
    track : float
        Distance between the wheel tracks of a two-channel file [m] (not in ERD files).
    units, x_units : str, optional
        Units of the elevations and of the spacing (m, mm, cm, um, in, ft), when the header
        lacks ``UNITSNAM`` / ``XUNITS`` or states them wrongly.
    byteorder : {"little", "big"}
        Byte order of binary data.

    Returns
    -------
    Profiles or TrackProfiles
        Positions and elevations in m; slopes by :func:`profiles_from_elevation`.
    """
    path = Path(validation.file_path("path", path))
    if byteorder not in ("little", "big"):
        raise ValueError(f"byteorder must be 'little' or 'big', got {byteorder!r}")
    track = validation.positive("track", track, "m")
    if not path.is_file():
        raise ValueError(f"path {str(path)!r} is not a file")
    lines = path.read_text(encoding="latin-1").splitlines()
    header, after_end = _erd_header(path, lines)
    scale = _channel_units(path, header, units)
    dx = header["dx"] * _x_scale(path, header, x_units)
    if any(line.strip() for line in lines[after_end:]):
        data = _erd_text_data(path, lines, after_end, header["n_chan"], header["n_rows"])
    else:
        data = _erd_binary_data(path, header, byteorder)
    if not np.all(np.isfinite(data)):
        raise ValueError(f"{path}: the data hold NaN or infinite values")
    x0 = 0.0
    if "XSTART" in header["keys"]:
        try:
            x0 = float(header["keys"]["XSTART"]) * _x_scale(path, header, x_units)
        except ValueError:
            raise ValueError(f"{path}: XSTART is not a number: "
                             f"{header['keys']['XSTART'].strip()!r}") from None
    x = x0 + np.arange(header["n_rows"]) * dx
    columns = _select_channels(path, data * scale, channels)
    return _from_channels(x, columns, track)


# ---------------------------------------------------------------- ERD: writing

def _channels_of(profiles) -> tuple[np.ndarray, np.ndarray, list[str], float]:
    """Positions, (M, n_chan) elevations, channel names and spacing of one profile or
    track pair."""
    if isinstance(profiles, TrackProfiles):
        parts, names = [profiles.left, profiles.right], ["Left", "Right"]
    elif isinstance(profiles, Profiles):
        parts, names = [profiles], ["Profile"]
    else:
        raise ValueError(f"profiles must be Profiles or TrackProfiles, got "
                         f"{type(profiles).__name__}")
    if parts[0].n_samples != 1:
        raise ValueError(f"write_erd writes one profile (n_samples == 1), got n_samples = "
                         f"{parts[0].n_samples}: write profiles[k] one at a time")
    x = parts[0].x
    # the one spacing ERD stores: the first step or the mean one, whichever rebuilds x best
    steps = np.arange(x.size)
    errors = {dx: np.max(np.abs(x[0] + steps * dx - x))
              for dx in (float(x[1] - x[0]), float((x[-1] - x[0]) / (x.size - 1)))}
    dx = min(errors, key=errors.get)
    if errors[dx] > 1e-9 * max(1.0, abs(x[-1])):
        raise ValueError("write_erd needs a uniformly spaced profile (ERD stores one "
                         "spacing); resample it first")
    return x, np.column_stack([p.elevation[0] for p in parts]), names, dx


def _erd_header_text(x: np.ndarray, dx: float, n_chan: int, names: list[str], binary: bool,
                     title: str) -> str:
    counts = (n_chan, x.size) + ((1, 1, 8) if binary else (-1, 1, 0))
    numbers = ",".join(f"{n:>10d}" for n in counts) + f",{dx!r:>16},{-1:>10d},"
    lines = [_ERD_ID, numbers, f"{'TITLE':<{_KEY}}{title}",
             f"{'SHORTNAM':<{_KEY}}" + "".join(f"{n:<{_KEY}}" for n in names).rstrip(),
             f"{'UNITSNAM':<{_KEY}}" + "".join(f"{'m':<{_KEY}}" for _ in names).rstrip(),
             f"{'GENNAME':<{_KEY}}Distance", f"{'XUNITS':<{_KEY}}m"]
    if x[0] != 0.0:
        lines.append(f"{'XSTART':<{_KEY}}{float(x[0])!r}")
    lines.append("END")
    return "\n".join(lines) + "\n"


def write_erd(path: str | os.PathLike, profiles: Profiles | TrackProfiles, *,
              binary: bool = False, title: str = "bvi_nb road profile",
              byteorder: str = "little", overwrite: bool = False) -> Path:
    """Write one profile (one channel) or one pair of tracks (two channels) as ERD.

    Elevations and positions are written in m. Text data: one row per sample, each number
    in the shortest form that reads back to the same double; binary data: IEEE doubles
    in a ``.bin`` file beside the header (module docstring). :func:`read_erd` returns the
    elevations bitwise.

    Parameters
    ----------
    path : str or path-like
        The ERD (header) file to write.
    profiles : Profiles or TrackProfiles
        One sample, uniformly spaced.
    binary : bool
        Binary data (``.bin`` file) instead of text.
    title : str
        The ``TITLE`` line (one line of text).
    byteorder : {"little", "big"}
        Byte order of binary data.
    overwrite : bool
        Replace existing files; refused otherwise.

    Returns
    -------
    Path
        The header file.
    """
    path = Path(validation.file_path("path", path))
    if byteorder not in ("little", "big"):
        raise ValueError(f"byteorder must be 'little' or 'big', got {byteorder!r}")
    if not isinstance(binary, bool | np.bool_):
        raise ValueError(f"binary must be True or False, got {binary!r}")
    if not isinstance(title, str) or "\n" in title or "\r" in title:
        raise ValueError(f"title must be one line of text, got {title!r}")
    x, data, names, dx = _channels_of(profiles)
    targets = [path] + ([path.with_suffix(".bin")] if binary else [])
    for target in targets:
        if target.exists() and not overwrite:
            raise FileExistsError(f"{target} exists; pass overwrite=True to replace it")
    header = _erd_header_text(x, dx, data.shape[1], names, binary, title)
    if binary:
        dtype = np.dtype(f"{'<' if byteorder == 'little' else '>'}f8")
        targets[1].write_bytes(np.ascontiguousarray(data, dtype=dtype).tobytes())
        path.write_text(header, encoding="latin-1")
    else:
        rows = "".join(" ".join(repr(float(v)) for v in row) + "\n" for row in data)
        path.write_text(header + rows, encoding="latin-1")
    return path


# ---------------------------------------------------------------- CSV

def _csv_rows(path: Path, delimiter: str | None) -> tuple[np.ndarray, list[int]]:
    """Numeric rows of a delimited file and their line numbers; one leading header row of
    text is skipped."""
    rows: list[list[float]] = []
    numbers: list[int] = []
    header_seen = False
    for number, line in enumerate(path.read_text(encoding="utf-8-sig").splitlines(), 1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        sep = delimiter
        if sep is None:
            sep = next((s for s in (",", ";") if s in text), None)
        tokens = [t.strip() for t in (text.split(sep) if sep else text.split())]
        try:
            values = [float(t) for t in tokens]
        except ValueError:
            if not rows and not header_seen:
                header_seen = True  # the one header row
                continue
            split = "" if delimiter is None else f" split at delimiter={delimiter!r}"
            raise ValueError(f"{path}: line {number}: not a row of numbers{split}: "
                             f"{text[:60]!r}") from None
        if len(values) not in (2, 3) or (rows and len(values) != len(rows[0])):
            expect = len(rows[0]) if rows else "2 or 3"
            raise ValueError(f"{path}: line {number}: {len(values)} columns, expected "
                             f"{expect} (distance, elevation[, right elevation])")
        rows.append(values)
        numbers.append(number)
    if len(rows) < 4:
        raise ValueError(f"{path}: {len(rows)} rows of numbers; a profile needs at least 4")
    return np.asarray(rows, dtype=float), numbers


def read_profile_csv(path: str | os.PathLike, *, units: str = "m", x_units: str = "m",
                     delimiter: str | None = None,
                     track: float = DEFAULT_TRACK) -> Profiles | TrackProfiles:
    """Read a profile from a delimited text file: distance, elevation[, right elevation].

    Columns: distance and elevation (one track, :class:`Profiles`), or distance, left and
    right elevation (:class:`TrackProfiles`). The separator is ``delimiter`` or, by
    default, ``,`` or ``;`` where a line has one, else white space (tabs too). One
    leading header line of text is skipped; ``#`` starts a comment. Distances must increase
    strictly (the spacing may vary; :func:`bvi_nb.iri.iri` and :func:`fit_psd
    <bvi_nb.roughness.fit_psd>` need it uniform).

    Parameters
    ----------
    path : str or path-like
        The file.
    units : str
        Units of the elevations: m, mm, cm, um, in or ft.
    x_units : str
        Units of the distances: the same choices.
    delimiter : str, optional
        Column separator.
    track : float
        Distance between the tracks of a three-column file [m].

    Returns
    -------
    Profiles or TrackProfiles
        In m, slopes by :func:`profiles_from_elevation`.
    """
    path = Path(validation.file_path("path", path))
    scale, x_scale = _unit_scale("units", units), _unit_scale("x_units", x_units)
    track = validation.positive("track", track, "m")
    if delimiter is not None and (not isinstance(delimiter, str) or not delimiter):
        raise ValueError(f"delimiter must be a non-empty string, got {delimiter!r}")
    if not path.is_file():
        raise ValueError(f"path {str(path)!r} is not a file")
    table, numbers = _csv_rows(path, delimiter)
    finite = np.all(np.isfinite(table), axis=1)
    if not np.all(finite):
        raise ValueError(f"{path}: line {numbers[int(np.argmin(finite))]}: NaN or infinite "
                         f"value")
    x = table[:, 0] * x_scale
    bad = np.flatnonzero(np.diff(x) <= 0)
    if bad.size:
        raise ValueError(f"{path}: line {numbers[bad[0] + 1]}: the distance "
                         f"{table[bad[0] + 1, 0]:g} does not increase (it must, strictly)")
    return _from_channels(x, table[:, 1:].T * scale, track)
