"""Propeller table readers against values read by hand from the shared files, and malformed input."""

import io
from pathlib import Path

import numpy as np
import pytest

from nrotor.model.components import (parse_apc_per3, parse_uiuc_static, read_apc_per3,
                               read_propeller_table, read_uiuc_static, size_from_name)
from nrotor.io.errors import InputError

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "propellers"


def test_uiuc_reader_hand_read_values():
    # apce_9x4.5_static_rd0995.txt: 16 rows; first "2499 0.0893 0.0393", row 10 "5157 0.0985 0.0386",
    # last "6922 0.1012 0.0392"
    t = read_uiuc_static(DATA / "uiuc_static" / "apce_9x4.5_static_rd0995.txt")
    rpm, ct, cp = t.static()
    assert (t.kind, t.diameter_in, t.pitch_in, rpm.size) == ("uiuc_static", 9.0, 4.5, 16)
    assert (rpm[0], ct[0], cp[0]) == (2499.0, 0.0893, 0.0393)
    assert (rpm[9], ct[9], cp[9]) == (5157.0, 0.0985, 0.0386)
    assert (rpm[-1], ct[-1], cp[-1]) == (6922.0, 0.1012, 0.0392)
    # midway between the rows 4830 (0.0978) and 5157 (0.0985): linear interpolation by hand
    mid = 0.5 * (4830 + 5157)
    assert float(t.ct_cp(mid)[0]) == pytest.approx(0.5 * (0.0978 + 0.0985), abs=1e-15)


def test_uiuc_crlf_and_unsorted_rows():
    # apcsp_9x6_static_0758ga.txt has CRLF line ends; first row "1430.000 0.096309 0.061975"
    t = read_uiuc_static(DATA / "uiuc_static" / "apcsp_9x6_static_0758ga.txt")
    assert (t.rpm[0], t.ct[0, 0], t.cp[0, 0]) == (1430.0, 0.096309, 0.061975)
    assert t.rpm.size == 19 and t.rpm[-1] == 5936.667
    # gwsdd_2.5x0.8_spec3: rows 12066.667 then 12053.333 (not monotonic): sorted on reading
    u = read_uiuc_static(DATA / "uiuc_static" / "gwsdd_2.5x0.8_spec3_static_0472rd.txt")
    assert np.all(np.diff(u.rpm) > 0)
    k = int(np.searchsorted(u.rpm, 12053.333))
    assert (u.ct[k, 0], u.ct[k + 1, 0]) == (0.059923, 0.060370)


def test_apc_reader_hand_read_values():
    # PER3_9x45MR.dat: title "9x4.5MR"; 24 blocks 3000..26000 rpm; block 3000 row J=0 (line 18):
    # Ct 0.1165 Cp 0.0477; block 4000 row J=0 (line 55): Ct 0.1166 Cp 0.0476; block 26000 J=0
    # (line 869): Ct 0.1272 Cp 0.0893.  Line 896 "0.68-NaN ..." is skipped.
    t = read_apc_per3(DATA / "apc_per3" / "PER3_9x45MR.dat")
    assert (t.name, t.diameter_in, t.pitch_in, t.rpm.size) == ("9x4.5MR", 9.0, 4.5, 24)
    assert t.rpm_range == (3000.0, 26000.0)
    assert t.skipped_rows == 1
    assert [float(x) for x in t.ct_cp(3000.0)] == [0.1165, 0.0477]
    assert [float(x) for x in t.ct_cp(4000.0)] == [0.1166, 0.0476]
    assert [float(x) for x in t.ct_cp(26000.0)] == [0.1272, 0.0893]
    # halfway between 3000 and 4000 rpm at J = 0: mean of the two rows (hand)
    assert float(t.ct_cp(3500.0)[0]) == pytest.approx(0.11655, abs=1e-15)


def test_apc_2020_format_with_14_columns():
    # PER3_9x45MRF-RH.dat (2020 format, 14 columns): block 1000, row J=0: Ct 0.1220 Cp 0.0522,
    # next row J = 0.03: Ct 0.1201
    t = read_propeller_table(DATA / "apc_per3" / "PER3_9x45MRF-RH.dat")
    assert t.kind == "apc_per3" and t.rpm[0] == 1000.0
    assert [float(x) for x in t.ct_cp(1000.0, 0.0)] == [0.1220, 0.0522]
    assert float(t.ct_cp(1000.0, 0.03)[0]) == pytest.approx(0.1201, abs=1e-15)


def test_all_shared_files_read():
    files = sorted((DATA / "uiuc_static").glob("*.txt")) + sorted((DATA / "apc_per3").glob("*.dat"))
    assert len(files) == 207 + 17
    for f in files:
        t = read_propeller_table(f)
        assert np.all(t.ct[:, 0] > 0) and np.all(np.diff(t.rpm) > 0)


def test_extrapolation_policy():
    t = read_uiuc_static(DATA / "uiuc_static" / "apce_9x4.5_static_rd0995.txt")
    # clamp (default): held at the end rows
    assert [float(x) for x in t.ct_cp(9000.0)] == [0.1012, 0.0392]
    assert [float(x) for x in t.ct_cp(1000.0)] == [0.0893, 0.0393]
    e = t.with_extrapolation("error")
    with pytest.raises(InputError, match=r"outside the table's rpm range \[2499, 6922\]") as info:
        e.ct_cp(np.array([3000.0, 9000.0]))
    assert "apce_9x4.5" in str(info.value) and "9000" in str(info.value)
    with pytest.raises(InputError):
        t.ct_cp(-1.0)


def test_size_from_name():
    assert size_from_name("PER3_95x5MR.dat") == (95.0, 5.0)  # file name is ambiguous ...
    t = read_apc_per3(DATA / "apc_per3" / "PER3_95x5MR.dat")
    assert (t.diameter_in, t.pitch_in) == (9.5, 5.0)          # ... so the title line is used


@pytest.mark.parametrize("text,match", [
    ("", "empty file"),
    ("RPM CT\n3000 0.1\n", "header 'RPM CT CP'"),
    ("RPM CT CP\n", "no data rows"),
    ("RPM CT CP\n3000 0.1 0.04\n4000 0.1\n", "line 3.*expected 3 numbers"),
    ("RPM CT CP\n3000 0.1 0.04\n4000 abc 0.04\n", "line 3.*'abc' is not a number"),
    ("RPM CT CP\n3000 -0.1 0.04\n", "line 2.*must be > 0"),
])
def test_uiuc_malformed(text, match):
    with pytest.raises(InputError, match=match) as info:
        parse_uiuc_static(io.StringIO(text), source="bad.txt")
    assert str(info.value).startswith("bad.txt")


_APC_HEAD = "  9x4.5MR  (x.dat)\n\n  PROP RPM =  3000\n\n  V J Pe Ct Cp PWR Torque Thrust\n"
_ROW0 = "  0.0 0.00 0.0000 0.1165 0.0477 0.006 0.128 0.219\n"
_ROW1 = "  0.5 0.03 0.0600 0.1150 0.0480 0.006 0.129 0.216\n"


@pytest.mark.parametrize("text,match", [
    ("  title only\n", "no 'PROP RPM =' block"),
    (_APC_HEAD + _ROW0, "fewer than 2 data rows"),
    (_APC_HEAD + _ROW0 + "  0.5 0.03 0.06 0.115 0.048\n", "line 7.*expected 8 or 14 columns"),
    (_APC_HEAD + _ROW1 + _ROW0, "line 6.*start at J = 0"),
    (_APC_HEAD + _ROW0 + _ROW0, "line 7.*J must increase"),
    (_APC_HEAD + _ROW0 + _ROW1 + "  PROP RPM =  2000\n" + _ROW0 + _ROW1, "line 8.*blocks must increase"),
    (_APC_HEAD + _ROW0 + _ROW1.replace("0.1150", "0.11x0"), "line 7.*not a number"),
])
def test_apc_malformed(text, match):
    with pytest.raises(InputError, match=match) as info:
        parse_apc_per3(io.StringIO(text), source="bad.dat")
    assert str(info.value).startswith("bad.dat")


def test_unknown_format(tmp_path):
    f = tmp_path / "x.csv"
    f.write_text("a;b;c\n1;2;3\n")
    with pytest.raises(InputError, match="not a propeller table"):
        read_propeller_table(f)
    with pytest.raises(InputError, match="cannot read"):
        read_propeller_table(tmp_path / "nope.txt")


def test_apc_reader_against_fastuav_catalogue_static_values():
    # The FAST-UAV catalogue (../shared/data/catalogs/fastuav/apc_mr_propellers.csv, parsed by another
    # project) lists Ct_static, Cp_static of the APC MR propellers: they are the J = 0 row of the
    # lowest-rpm block of the PER3 file.  Our reader must return the same 4-decimal numbers (exact).
    import csv
    path = DATA.parent / "catalogs" / "fastuav" / "apc_mr_propellers.csv"
    with open(path, newline="") as fh:
        cat = {r["Product Name"].replace(" ", "").upper(): r for r in csv.DictReader(fh, delimiter=";")}
    n = 0
    for f in sorted((DATA / "apc_per3").glob("*.dat")):
        t = read_apc_per3(f)
        row = cat.get(t.name.upper())
        if row is None:
            continue
        n += 1
        ct, cp = (float(x) for x in t.ct_cp(t.rpm[0], 0.0))
        assert (ct, cp) == (float(row["Ct_static"]), float(row["Cp_static"])), t.name
    assert n == 16  # every PER3 file but 9.5x5MR (the catalogue lists only 9.5x5MR-P3) has a catalogue row
