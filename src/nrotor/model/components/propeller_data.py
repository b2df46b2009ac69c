"""Readers for measured and computed propeller coefficient tables.

Two formats, both in the UIUC non-dimensional convention
:math:`C_T = T/(\\rho n^2 D^4)`, :math:`C_P = P/(\\rho n^3 D^5)` with ``n`` in rev/s:

* **UIUC static** (``<family>_<D>x<P>_static_<run>.txt``): a header line ``RPM CT CP`` then one row of
  three numbers per test speed (J = 0).  CRLF line ends are accepted.
* **APC PER3** (``PER3_<size>.dat``): a title line naming the size (``10x4.5MR``), then blocks that start
  with ``PROP RPM = <rpm>`` followed by rows ``V J Pe Ct Cp PWR Torque Thrust [...]`` (8 columns in the
  2014 files, 14 in the 2020 files).  Rows where APC printed ``-NaN`` (the solver did not converge; e.g.
  line 896 of ``PER3_9x45MR.dat``) are skipped and counted in :attr:`PropellerTable.skipped_rows`.

Any other malformed content raises :class:`~nrotor.io.errors.InputError` naming the file, the line and the
rule.  The result is a :class:`PropellerTable`: ``C_T`` and ``C_P`` on an rpm × J grid, with
:meth:`PropellerTable.ct_cp` interpolating bilinearly (linear in rpm, linear in J).

Out-of-range policy (documented, tested): outside the tabulated rpm range the coefficients are held at
the nearest end value (``extrapolation="clamp"``, the default: static coefficients vary slowly with rpm,
see ``docs/propeller_validation.md``) or an :class:`InputError` is raised (``extrapolation="error"``).
J is always clamped to [0, J_max of the table]; J < 0 (descending flight) is rejected.

Examples
--------
>>> import io
>>> t = parse_uiuc_static(io.StringIO("RPM CT CP\\n3000 0.10 0.04\\n5000 0.12 0.05\\n"),
...                       name="demo_10x5_static_x.txt")
>>> t.diameter_in, t.pitch_in
(10.0, 5.0)
>>> [round(float(x), 3) for x in t.ct_cp(4000.0)]
[0.11, 0.045]
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...io.errors import InputError

_SIZE = re.compile(r"(\d+(?:\.\d+)?)x(\d+(?:\.\d+)?)")
_RPM_LINE = re.compile(r"^\s*PROP\s+RPM\s*=\s*(\S+)\s*$")
_NUM = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


@dataclass(frozen=True, eq=False)
class PropellerTable:
    """Non-dimensional propeller coefficients on a grid.

    Attributes
    ----------
    name : str
        Size/identification (file stem or APC title).
    source : str
        File read (``"<stream>"`` when read from a stream).
    kind : str
        ``"uiuc_static"`` or ``"apc_per3"``.
    rpm : numpy.ndarray
        Increasing test speeds, rpm, shape (n_rpm,).
    j : numpy.ndarray
        Increasing advance ratios J = V/(n D), shape (n_j,); ``[0.0]`` for static data.
    ct, cp : numpy.ndarray
        C_T and C_P, shape (n_rpm, n_j).  For APC each block is resampled (linearly in J) onto the union
        J grid; above a block's largest J its last value is held.
    diameter_in, pitch_in : float or None
        Size parsed from the name (``None`` if the name carries none, e.g. ``cfnq_45p1``).
    skipped_rows : int
        Rows skipped because the file printed NaN.
    extrapolation : str
        ``"clamp"`` or ``"error"`` (rpm outside the table).

    Tables compare by identity (``eq=False``): they hold arrays.
    """

    name: str
    source: str
    kind: str
    rpm: np.ndarray
    j: np.ndarray
    ct: np.ndarray
    cp: np.ndarray
    diameter_in: float | None = None
    pitch_in: float | None = None
    skipped_rows: int = 0
    extrapolation: str = "clamp"
    blocks: tuple = field(default=(), repr=False, compare=False)

    def __post_init__(self):
        if self.extrapolation not in ("clamp", "error"):
            raise InputError("must be 'clamp' or 'error'", file=self.source, field="extrapolation",
                             value=self.extrapolation)

    @property
    def rpm_range(self) -> tuple[float, float]:
        return float(self.rpm[0]), float(self.rpm[-1])

    def with_extrapolation(self, mode: str) -> "PropellerTable":
        """A copy with another out-of-range policy."""
        return PropellerTable(self.name, self.source, self.kind, self.rpm, self.j, self.ct, self.cp,
                              self.diameter_in, self.pitch_in, self.skipped_rows, mode, self.blocks)

    def ct_cp(self, rpm, J=0.0):
        """Interpolated ``(C_T, C_P)`` at ``rpm`` and advance ratio ``J`` (broadcast).

        Linear in rpm between the two neighbouring test speeds, linear in J within the grid.
        See the module docstring for the out-of-range policy.
        """
        rpm = np.asarray(rpm, dtype=float)
        J = np.asarray(J, dtype=float)
        if np.any(~np.isfinite(rpm)) or np.any(rpm < 0):
            raise InputError("rpm must be finite and >= 0", file=self.source, field="rpm",
                             value=float(np.ravel(rpm)[np.argmax(~np.isfinite(np.ravel(rpm)) |
                                                                  (np.ravel(rpm) < 0))]))
        if np.any(~np.isfinite(J)) or np.any(J < 0):
            raise InputError("advance ratio J must be finite and >= 0", file=self.source,
                             field="J", value=float(np.min(J)))
        lo, hi = self.rpm_range
        if self.extrapolation == "error":
            out = (rpm < lo) | (rpm > hi)
            if np.any(out):
                raise InputError(f"outside the table's rpm range [{lo:g}, {hi:g}] "
                                 "(extrapolation = 'error')", file=self.source, field="rpm",
                                 value=float(np.ravel(rpm)[np.argmax(np.ravel(out))]))
        rpm, J = np.broadcast_arrays(rpm, J)
        ct = _bilinear(self.rpm, self.j, self.ct, rpm, J)
        cp = _bilinear(self.rpm, self.j, self.cp, rpm, J)
        return ct, cp

    def static(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(rpm, C_T, C_P)`` at J = 0 as rows of the file (no resampling)."""
        return self.rpm.copy(), self.ct[:, 0].copy(), self.cp[:, 0].copy()

    def to_dict(self) -> dict:
        return {"name": self.name, "source": self.source, "kind": self.kind,
                "rpm": self.rpm.tolist(), "j": self.j.tolist(), "ct": self.ct.tolist(),
                "cp": self.cp.tolist(), "diameter_in": self.diameter_in, "pitch_in": self.pitch_in,
                "skipped_rows": self.skipped_rows, "extrapolation": self.extrapolation}


def _bilinear(xg, yg, z, x, y):
    """Bilinear interpolation on a rectilinear grid, clamped at the edges."""
    x = np.clip(x, xg[0], xg[-1])
    y = np.clip(y, yg[0], yg[-1])
    if xg.size == 1:
        ix = np.zeros(x.shape, dtype=int)
        tx = np.zeros(x.shape)
        xg_n = 1
    else:
        ix = np.clip(np.searchsorted(xg, x, side="right") - 1, 0, xg.size - 2)
        tx = (x - xg[ix]) / (xg[ix + 1] - xg[ix])
        xg_n = 2
    if yg.size == 1:
        zx = z[ix, 0] if xg_n == 1 else z[ix, 0] * (1 - tx) + z[ix + 1, 0] * tx
        return zx
    iy = np.clip(np.searchsorted(yg, y, side="right") - 1, 0, yg.size - 2)
    ty = (y - yg[iy]) / (yg[iy + 1] - yg[iy])
    if xg_n == 1:
        return z[ix, iy] * (1 - ty) + z[ix, iy + 1] * ty
    z0 = z[ix, iy] * (1 - ty) + z[ix, iy + 1] * ty
    z1 = z[ix + 1, iy] * (1 - ty) + z[ix + 1, iy + 1] * ty
    return z0 * (1 - tx) + z1 * tx


def size_from_name(name: str) -> tuple[float | None, float | None]:
    """Diameter and pitch in inches from a name like ``apce_9x4.5_static_rd0995`` or ``10x4.5MR``.

    Examples
    --------
    >>> size_from_name("apce_11x5.5_static_kt0467.txt")
    (11.0, 5.5)
    >>> size_from_name("cfnq_45p1_static_1322rd.txt")
    (None, None)
    """
    m = _SIZE.search(name)
    if not m:
        return None, None
    return float(m.group(1)), float(m.group(2))


def _open(path_or_stream):
    if isinstance(path_or_stream, (str, Path)):
        p = Path(path_or_stream)
        try:
            text = p.read_text(encoding="utf-8", errors="replace")
        except OSError as err:
            raise InputError(f"cannot read propeller data file ({err.strerror})",
                             file=str(p)) from None
        return str(p), p.name, text
    return "<stream>", None, path_or_stream.read()


def _float(tok: str, src: str, lineno: int, what: str) -> float:
    if not _NUM.match(tok):
        raise InputError(f"{what}: {tok!r} is not a number", file=src, field=f"line {lineno}")
    return float(tok)


def parse_uiuc_static(stream, name: str | None = None, source: str | None = None,
                      extrapolation: str = "clamp") -> PropellerTable:
    """Parse a UIUC static file (``RPM CT CP`` header, rows of 3 numbers) from a path or text stream.

    Rules checked: the header is ``RPM CT CP``; every data row has exactly 3 numbers; rpm > 0; C_T and
    C_P are > 0; at least one row.  Rows are sorted by rpm (a few UIUC runs are not monotonic) and
    rows at the same rpm are averaged.
    """
    src, fname, text = _open(stream)
    src = source or src
    name = name or fname or src
    lines = text.splitlines()
    rows = []
    header_seen = False
    for lineno, line in enumerate(lines, start=1):
        toks = line.split()
        if not toks:
            continue
        if not header_seen:
            if [t.upper() for t in toks] != ["RPM", "CT", "CP"]:
                raise InputError("first line must be the header 'RPM CT CP' (UIUC static format)",
                                 file=src, field=f"line {lineno}", value=line.strip())
            header_seen = True
            continue
        if len(toks) != 3:
            raise InputError(f"expected 3 numbers (RPM CT CP), found {len(toks)}", file=src,
                             field=f"line {lineno}", value=line.strip())
        rpm, ct, cp = (_float(t, src, lineno, w) for t, w in zip(toks, ("RPM", "CT", "CP")))
        if not rpm > 0:
            raise InputError("RPM must be > 0", file=src, field=f"line {lineno}", value=rpm)
        if not (ct > 0 and cp > 0):
            raise InputError("static CT and CP must be > 0", file=src, field=f"line {lineno}",
                             value=line.strip())
        rows.append((rpm, ct, cp))
    if not header_seen:
        raise InputError("empty file: expected header 'RPM CT CP' and data rows", file=src)
    if not rows:
        raise InputError("no data rows after the header", file=src)
    a = np.array(rows)
    # a few UIUC runs are not monotonic in rpm (e.g. gwsdd_2.5x0.8_spec3 line 12): sort the rows,
    # and average rows measured at the same rpm
    rpm, inv = np.unique(a[:, 0], return_inverse=True)
    cnt = np.bincount(inv)
    ct = np.bincount(inv, a[:, 1]) / cnt
    cp = np.bincount(inv, a[:, 2]) / cnt
    d, p = size_from_name(name)
    return PropellerTable(name=name, source=src, kind="uiuc_static", rpm=rpm, j=np.zeros(1),
                          ct=ct[:, None], cp=cp[:, None], diameter_in=d, pitch_in=p,
                          extrapolation=extrapolation)


def parse_apc_per3(stream, name: str | None = None, source: str | None = None,
                   extrapolation: str = "clamp") -> PropellerTable:
    """Parse an APC PER3 performance file from a path or text stream.

    Rules checked: at least one ``PROP RPM =`` block; the rpm of each block is a number > 0 and the
    blocks increase; each data row has 8 or 14 columns, all numbers (rows containing ``NaN`` are skipped
    and counted); J increases within a block and starts at 0; every block has at least 2 rows.
    """
    src, fname, text = _open(stream)
    src = source or src
    lines = text.splitlines()
    title = next((ln.split()[0] for ln in lines if ln.strip()), None)
    if title is None:
        raise InputError("empty file: expected an APC PER3 title line and PROP RPM blocks", file=src)
    name = name or title
    blocks: list[tuple[float, list[tuple[float, float, float]]]] = []
    skipped = 0
    cur = None
    for lineno, line in enumerate(lines, start=1):
        m = _RPM_LINE.match(line)
        if m:
            rpm = _float(m.group(1), src, lineno, "PROP RPM")
            if not rpm > 0:
                raise InputError("PROP RPM must be > 0", file=src, field=f"line {lineno}", value=rpm)
            if blocks and not rpm > blocks[-1][0]:
                raise InputError(f"PROP RPM blocks must increase (previous {blocks[-1][0]:g})",
                                 file=src, field=f"line {lineno}", value=rpm)
            cur = (rpm, [], lineno)
            blocks.append(cur[:2])
            continue
        if cur is None:
            continue
        toks = line.split()
        if not toks or not (toks[0][0].isdigit() or toks[0][0] in "-+."):
            continue  # blank, column titles, units line
        if "nan" in line.lower():
            skipped += 1
            continue
        if len(toks) not in (8, 14):
            raise InputError(f"expected 8 or 14 columns (V J Pe Ct Cp PWR Torque Thrust ...), "
                             f"found {len(toks)}", file=src, field=f"line {lineno}",
                             value=line.strip())
        vals = [_float(t, src, lineno, "data") for t in toks]
        j, ct, cp = vals[1], vals[3], vals[4]
        rows = blocks[-1][1]
        if rows and not j > rows[-1][0]:
            raise InputError(f"J must increase within a block (previous {rows[-1][0]:g})",
                             file=src, field=f"line {lineno}", value=j)
        if not rows and j != 0.0:
            raise InputError("each PROP RPM block must start at J = 0", file=src,
                             field=f"line {lineno}", value=j)
        rows.append((j, ct, cp))
    if not blocks:
        raise InputError("no 'PROP RPM =' block found (APC PER3 format)", file=src)
    for rpm, rows in blocks:
        if len(rows) < 2:
            raise InputError("block has fewer than 2 data rows", file=src,
                             field=f"PROP RPM = {rpm:g}")
    jg = np.unique(np.concatenate([np.array(r)[:, 0] for _, r in blocks]))
    ct = np.empty((len(blocks), jg.size))
    cp = np.empty_like(ct)
    for k, (_, rows) in enumerate(blocks):
        a = np.array(rows)
        ct[k] = np.interp(jg, a[:, 0], a[:, 1])
        cp[k] = np.interp(jg, a[:, 0], a[:, 2])
    d, p = size_from_name(title)
    return PropellerTable(name=name, source=src, kind="apc_per3",
                          rpm=np.array([b[0] for b in blocks]), j=jg, ct=ct, cp=cp,
                          diameter_in=d, pitch_in=p, skipped_rows=skipped,
                          extrapolation=extrapolation,
                          blocks=tuple((b[0], np.array(b[1])) for b in blocks))


def read_uiuc_static(path, extrapolation: str = "clamp") -> PropellerTable:
    """Read a UIUC static propeller file (see :func:`parse_uiuc_static`)."""
    return parse_uiuc_static(path, extrapolation=extrapolation)


def read_apc_per3(path, extrapolation: str = "clamp") -> PropellerTable:
    """Read an APC PER3 ``.dat`` file (see :func:`parse_apc_per3`)."""
    return parse_apc_per3(path, extrapolation=extrapolation)


def read_propeller_table(path, extrapolation: str = "clamp") -> PropellerTable:
    """Read either format, chosen by content: a first line ``RPM CT CP`` is UIUC static, a file with
    ``PROP RPM =`` blocks is APC PER3; anything else is an :class:`InputError`."""
    src, _, text = _open(path)
    first = next((ln for ln in text.splitlines() if ln.strip()), "")
    if [t.upper() for t in first.split()] == ["RPM", "CT", "CP"]:
        return parse_uiuc_static(io.StringIO(text), name=Path(src).name, source=src,
                                 extrapolation=extrapolation)
    if "PROP RPM" in text:
        return parse_apc_per3(io.StringIO(text), source=src, extrapolation=extrapolation)
    raise InputError("not a propeller table: expected a UIUC static file (header 'RPM CT CP') or an "
                     "APC PER3 file ('PROP RPM =' blocks)", file=src, field="line 1",
                     value=first.strip()[:60])


__all__ = ["PropellerTable", "parse_uiuc_static", "parse_apc_per3", "read_uiuc_static",
           "read_apc_per3", "read_propeller_table", "size_from_name"]
