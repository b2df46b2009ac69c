"""The default propulsor-group sheet: a reconstruction of seed 002's 312-row data sheet.

Seed 002 (§V) optimises over "a total of 312 pairs of motor-propeller groups"
from supplier data sheets that are **not public**.  It prints Table 1 rows 1,
2 and 312 in full and, in Tables 2-4, further IDs with K_V, U_b, D_p and H_p.
This module rebuilds a sheet with the same structure, deterministically (no
randomness), and :func:`nrotor.design.catalog.default_groups` ships it as
``nrotor/data/seed002_groups.csv``.  **It is a reconstruction, not the
authors' data.**

Rules (all in ``docs/catalogues.md``):

1. *Printed rows* (:data:`SEED_ROWS`) are placed at their IDs with the printed
   values.  Seed conflict: ID 279 is 420 rpm/V, 22.2 V, 16 x 5.4 in in Table
   2 (three times) but 17 x 5.8 in in Table 4.  We keep Table 2's 16 x 5.4
   (it also continues the 278 = 15 x 5 sequence of the same motor) and put
   Table 4's 17 x 5.8 in on the same motor at ID 280.
2. *Blocks*: a supplier sheet lists one motor with several propellers in
   consecutive rows (IDs 1-2, 298-300 in the seed).  Each printed row sits in
   a hand-placed anchor block (:data:`ANCHOR_BLOCKS`) with neighbouring
   propellers of the standard list; the IDs between anchor blocks are filled
   by generated motors of three propellers each (the last ones of a gap may
   have two, or one).
3. *Sheets*: the seed's IDs are not monotonic in K_V (IDs 206/223 at 830/760
   follow ID 126 at 400), so the sheet is read as five supplier sheets
   (:data:`SHEETS`): K_V of generated motors is log-spaced between the
   neighbouring anchors (or the sheet's end values), rounded to 5 rpm/V.
4. *Battery voltage* of a generated motor: the standard cell count in
   {2, 3, 4, 6, 8, 12} nearest to ``N0(K_V) / (3.7 V K_V)``, with the
   no-load speed ``ln N0 = a + b ln K_V`` fitted on the printed rows
   (:data:`NO_LOAD_SPEED_FIT`).
5. *Propellers* of a generated motor: the standard sizes nearest (in ln D)
   to ``ln D = a + b ln K_V`` fitted on the printed rows
   (:data:`PROP_DIAMETER_FIT`); a supplier pairs small fast motors with
   small propellers, which this reproduces; sizes whose no-load tip speed
   ``pi D K_V U_b / 60`` exceeds :data:`TIP_SPEED_MAX_M_S` (230 m/s; the
   printed rows span 110-221 m/s) are skipped.
6. *Missing values* (motor mass, diameter, no-load current, resistance and
   current limit; propeller mass; battery capacity, mass, C rate and
   resistance; ESC) come from :class:`nrotor.design.estimation.EstimationRules`
   fitted on the shared FAST-UAV catalogues; a block's motor is sized for its
   largest propeller.  Rows of a block whose motor Table 1 prints (IDs 1-2,
   309-312) take that motor (marked estimated on IDs 309-311, which the seed
   does not print).  Every estimated value is listed in the row's
   ``estimated`` column, rounded to 3 significant digits.

Command line: ``python -m nrotor.design.default_catalog --write`` rebuilds the
shipped file (fitting on ``../shared/data``, or ``--data DIR``); ``--check``
exits 1 if the shipped file differs from a fresh build.
"""

from __future__ import annotations

import argparse
import io
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import pandas as pd

from ..io.errors import InputError
from ..io.units import RPM
from .catalog import DEFAULT_GROUPS_RESOURCE, ESTIMATED_SEPARATOR, from_file_table, write_catalog
from .estimation import CELL_VOLTAGE_V, NO_LOAD_VOLTAGE_V, EstimationRules, _sig, fit_loglog

__all__ = [
    "SEED_ROWS", "ANCHOR_BLOCKS", "SHEETS", "STANDARD_PROPS", "STANDARD_CELLS",
    "NO_LOAD_SPEED_FIT", "PROP_DIAMETER_FIT", "tip_speed_m_per_s", "TIP_SPEED_MAX_M_S",
    "N_GROUPS", "Block", "layout", "cells_for_kv", "choose_props", "build_default_groups",
    "default_groups_csv", "shipped_path", "main",
]

N_GROUPS = 312

#: rows printed in seed 002.  kv rpm/V, voltage V, prop D x H in; Table 1 also prints the
#: motor (d_m mm, m_m g, I_m0 A, R_m mohm) and B_p.
SEED_ROWS: dict[int, dict] = {
    1: dict(kv=2400, v=7.4, d=5, h=3, motor=(23, 16, 0.7, 230), blades=2, tables="Table 1"),
    2: dict(kv=2400, v=7.4, d=6, h=2, motor=(23, 16, 0.7, 230), blades=2, tables="Table 1"),
    312: dict(kv=100, v=44.4, d=29, h=9.5, motor=(86.8, 400, 1.4, 95), blades=2, tables="Table 1, Table 2"),
    118: dict(kv=465, v=22.2, d=14, h=4.8, tables="Table 2, Table 3"),
    120: dict(kv=465, v=22.2, d=16, h=5.4, tables="Table 2"),
    126: dict(kv=400, v=22.2, d=17, h=5.8, tables="Table 3"),
    206: dict(kv=830, v=14.8, d=12, h=4, tables="Table 3"),
    223: dict(kv=760, v=14.8, d=14, h=4.8, tables="Table 3"),
    244: dict(kv=400, v=22.2, d=17, h=5.8, tables="Table 2, Table 3"),
    274: dict(kv=280, v=22.2, d=22, h=6.6, tables="Table 4"),
    278: dict(kv=420, v=22.2, d=15, h=5, tables="Table 2"),
    279: dict(kv=420, v=22.2, d=16, h=5.4, tables="Table 2 (Table 4 prints 17 x 5.8: see ID 280)"),
    280: dict(kv=420, v=22.2, d=17, h=5.8, tables="Table 4 No. 3 (printed there as ID 279)"),
    293: dict(kv=135, v=44.4, d=22, h=6, tables="Table 4"),
    296: dict(kv=170, v=22.2, d=28, h=9.2, tables="Table 4"),
    298: dict(kv=170, v=44.4, d=18, h=6, tables="Table 4"),
    299: dict(kv=170, v=44.4, d=20, h=6, tables="Table 2"),
    300: dict(kv=170, v=44.4, d=22, h=6, tables="Table 2"),
    307: dict(kv=100, v=29.6, d=28, h=9.2, tables="Table 3"),
}

#: standard propeller sizes (diameter, pitch) in inches: the seed's printed sizes plus the
#: usual multirotor steps between them (pitch about a third of the diameter)
STANDARD_PROPS: tuple[tuple[float, float], ...] = (
    (5, 3), (6, 2), (6, 3), (7, 2.4), (8, 2.7), (9, 3), (10, 3.3), (11, 3.7), (12, 4), (13, 4.4),
    (14, 4.8), (15, 5), (16, 5.4), (17, 5.8), (18, 6), (20, 6), (22, 6), (22, 6.6), (24, 7.2),
    (26, 8.5), (27, 8.8), (28, 9.2), (29, 9.5),
)
#: generated rows keep the no-load tip speed at or below this (the printed rows reach 221 m/s)
TIP_SPEED_MAX_M_S = 230.0
STANDARD_CELLS = (2, 3, 4, 6, 8, 12)
PROPS_PER_MOTOR = 3


@dataclass(frozen=True)
class Block:
    """Consecutive rows of one motor: first ID, K_V (rpm/V), cells, propellers (D, H in inches)."""

    first_id: int
    kv_rpm_per_v: float
    cells: int
    props: tuple[tuple[float, float], ...]
    anchor: bool = False

    @property
    def last_id(self) -> int:
        return self.first_id + len(self.props) - 1


def _p(*labels: str) -> tuple[tuple[float, float], ...]:
    out = []
    for s in labels:
        d, h = s.split("x")
        out.append((float(d), float(h)))
    return tuple(out)


#: hand-placed blocks holding the printed rows (first ID, K_V, cells, propellers)
ANCHOR_BLOCKS: tuple[Block, ...] = (
    Block(1, 2400, 2, _p("5x3", "6x2"), True),
    Block(118, 465, 6, _p("14x4.8", "15x5", "16x5.4"), True),
    Block(124, 400, 6, _p("15x5", "16x5.4", "17x5.8"), True),
    Block(204, 830, 4, _p("10x3.3", "11x3.7", "12x4"), True),
    Block(221, 760, 4, _p("12x4", "13x4.4", "14x4.8"), True),
    Block(244, 400, 6, _p("17x5.8", "18x6"), True),
    Block(273, 280, 6, _p("20x6", "22x6.6", "24x7.2"), True),
    Block(277, 420, 6, _p("14x4.8", "15x5", "16x5.4", "17x5.8"), True),
    Block(292, 135, 12, _p("20x6", "22x6", "24x7.2"), True),
    Block(295, 170, 6, _p("26x8.5", "28x9.2", "29x9.5"), True),
    Block(298, 170, 12, _p("18x6", "20x6", "22x6"), True),
    Block(306, 100, 8, _p("27x8.8", "28x9.2", "29x9.5"), True),
    Block(309, 100, 12, _p("26x8.5", "27x8.8", "28x9.2", "29x9.5"), True),
)

#: supplier sheets: (first ID, last ID, K_V at the first ID, K_V at the last ID) in rpm/V
SHEETS: tuple[tuple[int, int, float, float], ...] = (
    (1, 126, 2400, 400),
    (127, 243, 2300, 400),
    (244, 276, 400, 250),
    (277, 291, 420, 180),
    (292, 312, 135, 100),
)

def _seed_fit(target: str):
    ids = sorted(SEED_ROWS)
    kv = [SEED_ROWS[i]["kv"] for i in ids]
    if target == "no_load_speed_rpm":
        y = [SEED_ROWS[i]["kv"] * SEED_ROWS[i]["v"] for i in ids]
    else:
        y = [SEED_ROWS[i]["d"] for i in ids]
    return fit_loglog({"kv_rpm_per_v": kv}, y, target)


#: rule 4: ln(K_V U_b) = a + b ln K_V, fitted on the printed rows of :data:`SEED_ROWS`
NO_LOAD_SPEED_FIT = _seed_fit("no_load_speed_rpm")
#: rule 5: ln D_p = a + b ln K_V, fitted on the printed rows of :data:`SEED_ROWS`
PROP_DIAMETER_FIT = _seed_fit("prop_diameter_in")


def cells_for_kv(kv_rpm_per_v: float) -> int:
    """Rule 4: standard cell count nearest ``N0(K_V) / (3.7 V K_V)``, N0 from :data:`NO_LOAD_SPEED_FIT`.

    >>> cells_for_kv(2400), cells_for_kv(830), cells_for_kv(400), cells_for_kv(100)
    (2, 4, 6, 12)
    """
    n0 = float(NO_LOAD_SPEED_FIT.predict(kv_rpm_per_v=kv_rpm_per_v))
    want = n0 / (CELL_VOLTAGE_V * kv_rpm_per_v)
    return min(STANDARD_CELLS, key=lambda c: (abs(c - want), c))


def tip_speed_m_per_s(diameter_in: float, kv_rpm_per_v: float, voltage_v: float) -> float:
    """No-load tip speed ``pi D K_V U_b / 60`` in m/s."""
    return math.pi * diameter_in * 0.0254 * kv_rpm_per_v * voltage_v / 60.0


def choose_props(kv_rpm_per_v: float, count: int) -> tuple[tuple[float, float], ...]:
    """Rule 5: the ``count`` standard propellers nearest (in ln D) the diameter of :data:`PROP_DIAMETER_FIT`.

    >>> choose_props(400, 3)
    ((15.0, 5.0), (16.0, 5.4), (17.0, 5.8))
    """
    target = math.log(float(PROP_DIAMETER_FIT.predict(kv_rpm_per_v=kv_rpm_per_v)))
    u = CELL_VOLTAGE_V * cells_for_kv(kv_rpm_per_v)
    allowed = [p for p in STANDARD_PROPS if tip_speed_m_per_s(p[0], kv_rpm_per_v, u) <= TIP_SPEED_MAX_M_S]
    ranked = sorted(allowed, key=lambda p: (abs(math.log(p[0]) - target), p[0], p[1]))
    return tuple(sorted((float(d), float(h)) for d, h in ranked[:count]))


def _split(n: int) -> list[int]:
    k = math.ceil(n / PROPS_PER_MOTOR)
    base, extra = divmod(n, k)
    return [base + 1] * extra + [base] * (k - extra)


def _fill(first: int, last: int, kv_left: float, left_incl: bool, kv_right: float,
          right_incl: bool) -> list[Block]:
    sizes = _split(last - first + 1)
    k = len(sizes)
    if left_incl and right_incl:
        ts = [j / (k - 1) for j in range(k)] if k > 1 else [0.0]
    elif left_incl:
        ts = [j / k for j in range(k)]
    elif right_incl:
        ts = [(j + 1) / k for j in range(k)]
    else:
        ts = [(j + 1) / (k + 1) for j in range(k)]
    blocks, next_id = [], first
    for t, size in zip(ts, sizes):
        kv = 5.0 * round(kv_left * (kv_right / kv_left) ** t / 5.0)
        cells = cells_for_kv(kv)
        blocks.append(Block(next_id, kv, cells, choose_props(kv, size)))
        next_id += size
    return blocks


def layout() -> list[Block]:
    """Rules 2-5: the 312 rows as consecutive motor blocks (anchors and generated)."""
    blocks: list[Block] = []
    for first, last, kv_first, kv_last in SHEETS:
        anchors = [b for b in ANCHOR_BLOCKS if first <= b.first_id <= last]
        cursor, kv_prev, prev_incl = first, kv_first, True
        for a in anchors + [None]:
            stop = (a.first_id - 1) if a is not None else last
            if stop >= cursor:
                kv_next = a.kv_rpm_per_v if a is not None else kv_last
                blocks += _fill(cursor, stop, kv_prev, prev_incl, kv_next, a is None)
            if a is not None:
                blocks.append(a)
                cursor, kv_prev, prev_incl = a.last_id + 1, a.kv_rpm_per_v, False
    ids = [i for b in blocks for i in range(b.first_id, b.last_id + 1)]
    if ids != list(range(1, N_GROUPS + 1)):   # a broken layout table is a programming error
        raise AssertionError("layout does not cover IDs 1..312 exactly once")
    return blocks


# ----------------------------------------------------------------------------- build
_MOTOR_FIELDS = ("motor_diameter", "motor_mass", "no_load_current", "resistance")


def _row_values(rules: EstimationRules, block: Block, i: int, printed_motor,
                own_motor: bool, sized: dict) -> tuple[dict, list[str]]:
    """File-unit values and estimated field names of row ``i`` of ``block``."""
    d_in, h_in = block.props[i]
    kv, u = block.kv_rpm_per_v, CELL_VOLTAGE_V * block.cells
    kv_si = kv * RPM
    big = max(block.props)
    estimated: list[str] = []
    if printed_motor is not None:
        d_mm, m_g, i0, r_mohm = printed_motor
        ft = rules.full_throttle(kv_si, u, r_mohm * 1e-3, i0, big[0] * 0.0254, big[1] * 0.0254)
        max_current = ft["current_a"]
        if not own_motor:     # the seed prints this motor on another row of the block
            estimated += list(_MOTOR_FIELDS)
        estimated.append("motor_max_current")
    else:
        if block.first_id not in sized:    # one motor per block
            sized[block.first_id] = rules.size_motor(kv_si, u, big[0] * 0.0254, big[1] * 0.0254)
        e = sized[block.first_id]
        d_mm, m_g, i0, r_mohm = (e.diameter_m * 1e3, e.mass_kg * 1e3, e.no_load_current_a,
                                 e.resistance_ohm * 1e3)
        max_current = e.max_current_a
        estimated += list(_MOTOR_FIELDS) + ["motor_max_current"]
    d_mm, m_g, i0, r_mohm = (_sig(d_mm, 3), _sig(m_g, 3), _sig(i0, 3), _sig(r_mohm, 3))
    max_current = _sig(max_current, 3)
    # this row's propeller at full throttle on the (rounded) motor: battery sizing
    ft = rules.full_throttle(kv_si, u, r_mohm * 1e-3, i0, d_in * 0.0254, h_in * 0.0254)
    bat = rules.size_battery(u, ft["thrust_n"], ft["current_a"])
    esc = rules.size_esc(max_current)
    estimated += ["prop_mass", "battery_capacity", "battery_mass", "battery_resistance",
                  "battery_max_discharge_c", "esc_max_current", "esc_resistance", "esc_mass"]
    values = {
        "kv_rpm_per_v": kv, "battery_voltage_v": round(u, 6), "battery_cells": block.cells,
        "motor_diameter_mm": d_mm, "motor_mass_g": m_g, "no_load_current_a": i0,
        "no_load_voltage_v": NO_LOAD_VOLTAGE_V, "resistance_mohm": r_mohm,
        "motor_max_current_a": max_current,
        "prop_diameter_in": d_in, "prop_pitch_in": h_in, "prop_blades": 2,
        "prop_mass_g": _sig(float(rules.prop_mass_kg(d_in * 0.0254)) * 1e3, 3),
        "battery_capacity_mah": bat["capacity_mah"], "battery_mass_g": _sig(bat["mass_kg"] * 1e3, 3),
        "battery_resistance_mohm": _sig(bat["resistance_ohm"] * 1e3, 3),
        "battery_max_discharge_c": bat["max_discharge_c"],
        "esc_max_current_a": esc["max_current_a"], "esc_resistance_mohm": _sig(esc["resistance_ohm"] * 1e3, 3),
        "esc_mass_g": _sig(esc["mass_kg"] * 1e3, 3),
    }
    return values, estimated


def build_default_groups(rules: EstimationRules | None = None, data_dir=None) -> pd.DataFrame:
    """Build the 312-row sheet (SI columns, validated like a loaded file).

    Parameters
    ----------
    rules : EstimationRules, optional
        Fitted rules; by default fitted on the FAST-UAV catalogues in ``data_dir``.
    data_dir : path-like, optional
        The shared data folder (default ``<repo>/../shared/data``).
    """
    rules = rules if rules is not None else EstimationRules.from_data(data_dir)
    rows, sized = [], {}
    for block in layout():
        printed_motor = None
        for j in range(len(block.props)):
            sid = block.first_id + j
            s = SEED_ROWS.get(sid)
            if s is not None and "motor" in s:
                printed_motor = s["motor"]
        for j in range(len(block.props)):
            sid = block.first_id + j
            s = SEED_ROWS.get(sid)
            values, estimated = _row_values(rules, block, j, printed_motor,
                                            own_motor=s is not None and "motor" in s, sized=sized)
            if s is not None:
                if (s["kv"], s["v"], s["d"], s["h"]) != (values["kv_rpm_per_v"], values["battery_voltage_v"],
                                                         values["prop_diameter_in"], values["prop_pitch_in"]):
                    raise AssertionError(f"anchor block disagrees with printed row {sid}")
                source = "seed 002 " + s["tables"]
                note = ""
            else:
                source = "reconstructed"
                note = ("motor of seed 002 Table 1 (same block)" if printed_motor is not None else
                        f"motor sized for {max(block.props)[0]:g} x {max(block.props)[1]:g} in")
            rows.append({"id": sid, "source": source, **values,
                         "estimated": ESTIMATED_SEPARATOR.join(estimated), "notes": note})
    table = pd.DataFrame(rows).astype(str)
    return from_file_table(table, "groups", file="<default catalogue build>")


def default_groups_csv(df: pd.DataFrame | None = None, **kwargs) -> str:
    """The sheet as the text of the shipped CSV file."""
    df = build_default_groups(**kwargs) if df is None else df
    buf = io.StringIO()
    write_catalog(df, buf, "groups")
    return buf.getvalue()


def shipped_path() -> Path:
    """Path of the shipped file in the source tree (``src/nrotor/data/seed002_groups.csv``)."""
    return Path(__file__).resolve().parents[1] / "data" / DEFAULT_GROUPS_RESOURCE


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``python -m nrotor.design.default_catalog [--write [PATH] | --check] [--data DIR]``."""
    ap = argparse.ArgumentParser(prog="python -m nrotor.design.default_catalog",
                                 description="Rebuild the reconstructed seed-002 group sheet.")
    ap.add_argument("--write", nargs="?", const=str(shipped_path()), default=None, metavar="PATH",
                    help="write the sheet (default: the shipped file)")
    ap.add_argument("--check", action="store_true", help="exit 1 if the shipped file differs from a build")
    ap.add_argument("--data", default=None, help="shared data folder (default ../shared/data)")
    args = ap.parse_args(argv)
    try:
        text = default_groups_csv(data_dir=args.data)
    except InputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args.write:
        Path(args.write).write_text(text, encoding="utf-8")
        print(f"wrote {N_GROUPS} groups to {args.write}")
    if args.check:
        same = shipped_path().read_text(encoding="utf-8") == text
        print("shipped file is up to date" if same else "shipped file differs from a fresh build")
        return 0 if same else 1
    if not args.write and not args.check:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":  # pragma: no cover - command-line entry
    raise SystemExit(main())
