"""The shipped default catalogue: the 312-row reconstruction of seed 002's group sheet."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from nrotor.design.catalog import default_groups
from nrotor.design.default_catalog import (build_default_groups, default_groups_csv, layout,
                                           shipped_path, tip_speed_m_per_s, TIP_SPEED_MAX_M_S)
from nrotor.design.estimation import EstimationRules

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
RPM = 2 * math.pi / 60

# Copied by hand from /work/shared/seeds/002_f91da7df1aee89f3.txt (independent of SEED_ROWS):
# Table 1: ID, K_V rpm/V, U_b V, d_m mm, m_m g, I_m0 A, R_m mohm, D_p in, H_p in, B_p
TABLE1 = [(1, 2400, 7.4, 23, 16, 0.7, 230, 5, 3, 2),
          (2, 2400, 7.4, 23, 16, 0.7, 230, 6, 2, 2),
          (312, 100, 44.4, 86.8, 400, 1.4, 95, 29, 9.5, 2)]
# Tables 2-4: ID, K_V, U_b, D_p, H_p  (279 as in Table 2; Table 4's 17 x 5.8 is placed at 280)
TABLES234 = [(118, 465, 22.2, 14, 4.8), (244, 400, 22.2, 17, 5.8), (300, 170, 44.4, 22, 6),
             (299, 170, 44.4, 20, 6), (120, 465, 22.2, 16, 5.4), (279, 420, 22.2, 16, 5.4),
             (278, 420, 22.2, 15, 5), (312, 100, 44.4, 29, 9.5), (126, 400, 22.2, 17, 5.8),
             (206, 830, 14.8, 12, 4), (307, 100, 29.6, 28, 9.2), (223, 760, 14.8, 14, 4.8),
             (296, 170, 22.2, 28, 9.2), (293, 135, 44.4, 22, 6), (274, 280, 22.2, 22, 6.6),
             (298, 170, 44.4, 18, 6), (280, 420, 22.2, 17, 5.8)]
MOTOR_FIELDS = {"motor_diameter", "motor_mass", "no_load_current", "resistance"}


@pytest.fixture(scope="module")
def g():
    return default_groups().set_index("id", drop=False)


def test_shipped_file_equals_a_fresh_build():
    # the build fits on ../shared/data and is deterministic: the committed CSV must be its output
    fresh = default_groups_csv(data_dir=DATA)
    assert shipped_path().read_text(encoding="utf-8") == fresh


def test_312_rows_with_ids_1_to_312(g):
    assert len(g) == 312 and g.id.tolist() == list(range(1, 313))


@pytest.mark.parametrize("row", TABLE1)
def test_table1_rows_are_printed_values_not_estimates(g, row):
    i, kv, u, dm, mm, i0, r, d, h, b = row
    x = g.loc[i]
    assert x.kv_rad_per_s_per_v == pytest.approx(kv * RPM, rel=1e-12)
    assert x.battery_voltage_v == pytest.approx(u)
    assert x.motor_diameter_m == pytest.approx(dm * 1e-3) and x.motor_mass_kg == pytest.approx(mm * 1e-3)
    assert x.no_load_current_a == pytest.approx(i0) and x.resistance_ohm == pytest.approx(r * 1e-3)
    assert x.prop_diameter_m == pytest.approx(d * 0.0254) and x.prop_pitch_m == pytest.approx(h * 0.0254)
    assert x.prop_blades == b
    assert not (MOTOR_FIELDS | {"kv", "battery_voltage", "prop_diameter", "prop_pitch", "prop_blades"}) & set(
        x.estimated.split("|"))
    assert x.source.startswith("seed 002 Table 1")


@pytest.mark.parametrize("row", TABLES234)
def test_rows_of_tables_2_to_4_sit_at_their_ids(g, row):
    i, kv, u, d, h = row
    x = g.loc[i]
    assert (x.kv_rad_per_s_per_v / RPM, x.battery_voltage_v) == pytest.approx((kv, u), rel=1e-12)
    assert (x.prop_diameter_m / 0.0254, x.prop_pitch_m / 0.0254) == pytest.approx((d, h), rel=1e-12)
    assert x.source.startswith("seed 002 Table")
    if i not in (1, 2, 312):
        # the seed is silent on these motors: every motor value is marked estimated
        assert MOTOR_FIELDS <= set(x.estimated.split("|"))


def test_only_printed_rows_claim_a_seed_source(g):
    printed = {r[0] for r in TABLE1} | {r[0] for r in TABLES234}
    assert set(g.id[g.source.str.startswith("seed 002")]) == printed
    assert (g.source[~g.id.isin(printed)] == "reconstructed").all()
    # every value of a reconstructed row that the layout does not set is marked estimated
    for est in g.estimated[~g.id.isin(printed)]:
        assert MOTOR_FIELDS | {"battery_capacity", "battery_mass", "prop_mass"} <= set(est.split("|"))


def test_ranges_of_the_sheet(g):
    kv = g.kv_rad_per_s_per_v / RPM
    assert kv.min() == 100 and kv.max() == 2400
    # U_b = 3.7 V x cells, 2S..12S
    np.testing.assert_allclose(g.battery_voltage_v, 3.7 * g.battery_cells, rtol=1e-12)
    assert set(g.battery_cells) <= {2, 3, 4, 6, 8, 12} and g.battery_cells.min() == 2 and g.battery_cells.max() == 12
    d_in = g.prop_diameter_m / 0.0254
    assert d_in.min() == pytest.approx(5) and d_in.max() == pytest.approx(29)
    assert (g.prop_blades == 2).all()
    # every number is given, except the usable fraction that the sheet leaves to the study
    cols = [c for c in g.columns if c not in ("id", "source", "estimated", "notes", "battery_usable_fraction")]
    assert np.isfinite(g[cols].to_numpy(dtype=float)).all()
    assert g.battery_usable_fraction.isna().all()


def test_generated_pairings_are_plausible(g):
    printed = {r[0] for r in TABLE1} | {r[0] for r in TABLES234}
    rec = g[~g.id.isin(printed)]
    tip = [tip_speed_m_per_s(d / 0.0254, kv / RPM, u) for d, kv, u in
           zip(rec.prop_diameter_m, rec.kv_rad_per_s_per_v, rec.battery_voltage_v)]
    # no-load tip speed within the printed rows' span (110..221 m/s) widened to the 230 m/s cap
    assert min(tip) > 100 and max(tip) <= TIP_SPEED_MAX_M_S
    # a motor of higher K_V gets a smaller propeller on average (the supplier pattern of Table 1)
    slope = np.polyfit(np.log(g.kv_rad_per_s_per_v), np.log(g.prop_diameter_m), 1)[0]
    assert slope < -0.3


def test_rows_of_one_block_share_the_motor_and_the_sized_prop_is_within_limits(g):
    rules = EstimationRules.from_data(DATA)
    blocks = layout()
    for b in blocks:
        rows = g.loc[b.first_id:b.last_id]
        for col in ("kv_rad_per_s_per_v", "motor_mass_kg", "resistance_ohm", "no_load_current_a",
                    "motor_max_current_a"):
            assert rows[col].nunique() == 1, (b.first_id, col)
        # full throttle of every propeller of the block stays at or below the motor's current limit;
        # the limit is the largest propeller's full-throttle current, rounded to 3 digits (0.5 %)
        x = rows.iloc[0]
        for _, r in rows.iterrows():
            ft = rules.full_throttle(r.kv_rad_per_s_per_v, r.battery_voltage_v, r.resistance_ohm,
                                     r.no_load_current_a, r.prop_diameter_m, r.prop_pitch_m)
            assert ft["current_a"] <= x.motor_max_current_a * 1.005
        # ESC rated above the motor's limit; battery C rate covers 4 motors at their limit... by design
        assert (rows.esc_max_current_a >= rows.motor_max_current_a).all()


def test_ids_126_and_244_differ_in_the_motor(g):
    # the seed prints both as 400 rpm/V, 22.2 V, 17 x 5.8 in; ours are different motors because their
    # blocks end on different largest propellers (17 x 5.8 vs 18 x 6)
    assert g.loc[244].motor_mass_kg > g.loc[126].motor_mass_kg


def test_build_with_given_rules_is_deterministic():
    rules = EstimationRules.from_data(DATA)
    a = build_default_groups(rules)
    b = build_default_groups(rules)
    assert a.equals(b)
