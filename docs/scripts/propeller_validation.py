"""Compare seed 002 eq. (8) with UIUC static measurements and APC PER3 data.

Writes ``docs/img/propeller_validation.png`` and ``docs/img/propeller_validation_all.png`` and prints the
Markdown tables of ``docs/propeller_validation.md``.  Run from the repository root:

    python3 docs/scripts/propeller_validation.py

Matching rule: an APC PER3 multirotor file and a UIUC static file of an APC-made propeller (family name
starting with ``apc``) with the same diameter and pitches within 0.25 in.  Typical speed: 5000 rpm (inside
every matched UIUC run and every APC table).  "Mean" columns average |relative error| over the data rows of
that file (UIUC: its measured speeds; APC: the J = 0 row of every rpm block).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "data" / "propellers"
sys.path.insert(0, str(ROOT / "src"))

from nrotor.model.components import (BladeElementPropeller, read_apc_per3,  # noqa: E402
                               read_uiuc_static)
from nrotor.io.units import INCH  # noqa: E402

TYPICAL_RPM = 5000.0
PITCH_TOL_IN = 0.25


def eq8_uiuc(d_in, p_in, blades=2):
    """Eq. (8) as UIUC C_T, C_P (constant in rpm)."""
    p = BladeElementPropeller(diameter_m=d_in * INCH, pitch_m=p_in * INCH, blades=blades)
    ct, cp = p.ct_cp(TYPICAL_RPM)
    return float(ct), float(cp)


def blade_count(name: str) -> int:
    for b in (3, 4):
        if f"_{b}b_" in name:
            return b
    return 2


def load():
    apc = [read_apc_per3(f) for f in sorted((DATA / "apc_per3").glob("*.dat"))]
    uiuc = [read_uiuc_static(f) for f in sorted((DATA / "uiuc_static").glob("*.txt"))]
    return apc, uiuc


def matches(apc, uiuc):
    out = []
    for a in apc:
        for u in uiuc:
            if (u.name.startswith("apc") and u.diameter_in == a.diameter_in and u.pitch_in is not None
                    and abs(u.pitch_in - a.pitch_in) <= PITCH_TOL_IN and blade_count(u.name) == 2):
                out.append((a, u))
    return out


def row(t):
    """Errors of eq. (8) against one table: (ct8, cp8, ct_typ, cp_typ, e_ct, e_cp, mean_ct, mean_cp)."""
    ct8, cp8 = eq8_uiuc(t.diameter_in, t.pitch_in)
    ct_t, cp_t = (float(x) for x in t.ct_cp(TYPICAL_RPM))
    rpm, ct, cp = t.static()
    return dict(ct8=ct8, cp8=cp8, ct=ct_t, cp=cp_t, e_ct=ct8 / ct_t - 1, e_cp=cp8 / cp_t - 1,
                m_ct=float(np.mean(np.abs(ct8 / ct - 1))), m_cp=float(np.mean(np.abs(cp8 / cp - 1))),
                rpm=(float(rpm[0]), float(rpm[-1])))


def markdown_matches(pairs):
    lines = ["| APC PER3 file | UIUC file | source | D x P (in) | rpm range | C_T eq.8 | C_T data "
             "| err C_T | C_P eq.8 | C_P data | err C_P | mean abs err C_T | mean abs err C_P |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    seen = set()
    for a, u in pairs:
        for src, t in (("APC", a), ("UIUC", u)):
            key = (t.name, src)
            if key in seen:
                continue
            seen.add(key)
            r = row(t)
            lines.append(
                f"| {a.name} | {u.name.replace('.txt', '')} | {src} | {t.diameter_in:g} x {t.pitch_in:g} "
                f"| {r['rpm'][0]:.0f}-{r['rpm'][1]:.0f} | {r['ct8']:.4f} | {r['ct']:.4f} "
                f"| {100 * r['e_ct']:+.1f} % | {r['cp8']:.4f} | {r['cp']:.4f} | {100 * r['e_cp']:+.1f} % "
                f"| {100 * r['m_ct']:.1f} % | {100 * r['m_cp']:.1f} % |")
    return "\n".join(lines)


def summary(tables, label):
    e_ct = np.array([row(t)["e_ct"] for t in tables])
    e_cp = np.array([row(t)["e_cp"] for t in tables])

    def stats(e):
        q = np.percentile(100 * e, [10, 50, 90])
        return f"{100 * np.mean(np.abs(e)):.1f} % | {q[1]:+.1f} % | {q[0]:+.1f} % .. {q[2]:+.1f} %"
    return (f"| {label} | {len(tables)} | C_T | {stats(e_ct)} |\n"
            f"| {label} | {len(tables)} | C_P | {stats(e_cp)} |")


def plot(pairs, apc, uiuc, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tables = {}
    for a, u in pairs:
        tables.setdefault(a.name, a)
        tables.setdefault(u.name, u)
    diameters = sorted({t.diameter_in for t in tables.values()})
    fig, axes = plt.subplots(2, len(diameters), figsize=(4.2 * len(diameters), 7.0), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for col, d in enumerate(diameters):
        group = [t for t in tables.values() if t.diameter_in == d]
        sizes = sorted({t.pitch_in for t in group})  # one colour per geometry (and eq. 8 line)
        for t in sorted(group, key=lambda t: (t.pitch_in, t.kind, t.name)):
            c = colours[sizes.index(t.pitch_in) % len(colours)]
            style = "--" if t.kind == "apc_per3" else "-"
            if t.name.endswith("RH"):
                style = "-."
            rpm, ct, cp = t.static()
            keep = rpm <= 16000
            lab = t.name.replace("_static", "").replace(".txt", "")
            axes[0, col].plot(rpm[keep], ct[keep], style, color=c, label=lab)
            axes[1, col].plot(rpm[keep], cp[keep], style, color=c)
            ct8, cp8 = eq8_uiuc(t.diameter_in, t.pitch_in)
            axes[0, col].axhline(ct8, ls=":", lw=2, color=c)
            axes[1, col].axhline(cp8, ls=":", lw=2, color=c)
        axes[0, col].set_title(f"{d:g} in: data (lines), eq. (8) (dotted)", fontsize=10)
        axes[0, col].legend(fontsize=7)
        for r, name in ((0, "C_T"), (1, "C_P")):
            axes[r, col].set_xlabel("rpm")
            axes[r, col].set_ylabel(name)
            axes[r, col].set_xlim(0, 16000)
            axes[r, col].grid(alpha=0.3)
    fig.suptitle("Seed 002 eq. (8) vs UIUC static (solid) and APC PER3 J = 0 (dashed; RH files dash-dot)",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(out_dir / "propeller_validation.png", dpi=100)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for tables, mk, lab in ((uiuc2(uiuc), "o", "UIUC static (measured)"), (apc, "s", "APC PER3 (computed)")):
        x = [t.pitch_in / t.diameter_in for t in tables]
        r = [row(t) for t in tables]
        axes[0].plot(x, [v["ct8"] / v["ct"] for v in r], mk, ms=4, alpha=0.7, label=lab)
        axes[1].plot(x, [v["cp8"] / v["cp"] for v in r], mk, ms=4, alpha=0.7, label=lab)
    for ax, name in zip(axes, ("C_T", "C_P")):
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xlabel("pitch / diameter")
        ax.set_ylabel(f"{name} eq. (8) / {name} data at 5000 rpm", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("All 2-blade propellers with a size in the name (data held at the nearest end outside its rpm range)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out_dir / "propeller_validation_all.png", dpi=110)
    plt.close(fig)


def uiuc2(uiuc):
    return [u for u in uiuc if u.diameter_in is not None and blade_count(u.name) == 2]


def main():
    apc, uiuc = load()
    pairs = matches(apc, uiuc)
    out = ROOT / "docs" / "img"
    out.mkdir(parents=True, exist_ok=True)
    plot(pairs, apc, uiuc, out)
    print("Matched pairs (APC file, UIUC file):")
    for a, u in pairs:
        print(f"- {a.name} <-> {u.name}")
    print()
    print(markdown_matches(pairs))
    print()
    print("| dataset | propellers | coefficient | mean abs err at 5000 rpm | median err | 10 % .. 90 % |")
    print("|---|---|---|---|---|---|")
    print(summary(uiuc2(uiuc), "UIUC static, 2 blades"))
    print(summary([u for u in uiuc2(uiuc) if u.pitch_in / u.diameter_in <= 0.6],
                  "UIUC static, 2 blades, P/D <= 0.6"))
    print(summary([u for u in uiuc2(uiuc) if u.name.startswith("apc")], "UIUC static, APC-made"))
    print(summary(apc, "APC PER3 MR"))


if __name__ == "__main__":
    main()
