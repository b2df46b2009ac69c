"""Speed of the full coaxial-hexacopter study of seed 002 (Tables 2-3, Fig. 5).

312 x 312 group pairs x 5 masses x 3 recovery times = 1,460,160 designs, with
pruning by bounds on (the default): prints the designs screened and evaluated
per second, the share removed by the screening and by the bounds, and the
total time.  Pruning off (every feasible design gets its DOC, Algorithm 1
literally) would take far too long to run here, so its time is *projected*
from the measured cost of one DOC evaluation in the pruned run (said so in
the output); ``--no-prune-sample N`` measures that cost on N random feasible
designs instead.

    python benchmarks/study_speed.py [--workers 2] [--store PATH] [--json-out PATH]

Before the study it times the screening of every design of the study (all 312 x 312 pairs at the 5 masses)
with today's code and with the baseline (``--baseline REV``, default c931ade: before the power-train physics
got one home in ``model/``), alternately in separate processes of this run, and prints both medians and
their ratio; ``--screening-only`` stops there.

Timings on a shared machine are indicative only.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "examples" / "coaxial_hexacopter_study.toml"


#: the screening of the whole study, run in a child process against one source tree (argv: study path,
#: repeats); it prints one JSON line with the per-call times and the feasible count
_SCREEN_CHILD = r"""
import itertools, json, sys, time
import numpy as np
from nrotor.design.study import load_study
from nrotor.design.evaluate_design import GroupTable, screen
study = load_study(sys.argv[1])
g = GroupTable.for_study(study)
combos = np.array(list(itertools.product(range(len(g.ids)), repeat=2)), dtype=np.int64)
screen(study, g, combos, study.masses_kg[0])          # warm-up (numba compile / cache load)
times, feasible = [], 0
for _ in range(int(sys.argv[2])):
    t = time.perf_counter()
    feasible = sum(int(screen(study, g, combos, m).feasible.sum()) for m in study.masses_kg)
    times.append(time.perf_counter() - t)
print(json.dumps({"times": times, "feasible": feasible}))
"""


def _baseline_tree(rev: str) -> Path:
    """``src/`` of revision ``rev`` unpacked into a temporary folder (``git archive``)."""
    out = Path(tempfile.mkdtemp(prefix="nrotor-baseline-"))
    tar = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "src"], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(out)], input=tar, check=True)
    return out / "src"


def screening_comparison(rev: str, repeats: int = 5, rounds: int = 2) -> dict:
    """Median screening time of the whole study, today vs ``rev`` (alternating child processes)."""
    base = _baseline_tree(rev)
    env1 = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    env0 = dict(os.environ, PYTHONPATH=str(base))
    res = {"today": [], "baseline": []}
    feas = {}
    for _ in range(rounds):
        for name, env in (("baseline", env0), ("today", env1)):
            r = subprocess.run([sys.executable, "-c", _SCREEN_CHILD, str(STUDY), str(repeats)], env=env,
                               capture_output=True, text=True, cwd=tempfile.gettempdir())
            if r.returncode != 0:
                raise SystemExit(f"screening run ({name}) failed:\n{r.stderr[-2000:]}")
            d = json.loads(r.stdout.strip().splitlines()[-1])
            res[name] += d["times"]
            feas[name] = d["feasible"]
    return {"today_s": statistics.median(res["today"]), "baseline_s": statistics.median(res["baseline"]),
            "today_min_s": min(res["today"]), "baseline_min_s": min(res["baseline"]),
            "feasible_today": feas["today"], "feasible_baseline": feas["baseline"], "rev": rev}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--store", default=None, help="results store (default: a fresh temporary file)")
    ap.add_argument("--json-out", default=None, help="write the full StudyResult as JSON here")
    ap.add_argument("--no-prune-sample", type=int, default=0,
                    help="time N random feasible designs with pruning off (default: project only)")
    ap.add_argument("--baseline", default="c931ade", help="revision the screening is compared with")
    ap.add_argument("--screening-only", action="store_true", help="only the screening before/after comparison")
    args = ap.parse_args(argv)
    c = screening_comparison(args.baseline)
    print(f"screening of every design (312 x 312 pairs x 5 masses), median of 10 calls per side:")
    print(f"  today                 {c['today_s']:.3f} s  (min {c['today_min_s']:.3f} s), "
          f"{c['feasible_today']} feasible")
    print(f"  baseline {c['rev']:<12} {c['baseline_s']:.3f} s  (min {c['baseline_min_s']:.3f} s), "
          f"{c['feasible_baseline']} feasible")
    print(f"  today / baseline speed: {c['baseline_s'] / c['today_s']:.3f}  (>= 1: not slower)"
          + ("" if c["feasible_today"] == c["feasible_baseline"] else "  FEASIBLE COUNTS DIFFER"))
    if args.screening_only:
        return 0
    from nrotor.design.optimize import run_study
    from nrotor.design.study import load_study
    study = load_study(STUDY)
    store = args.store or os.path.join(tempfile.mkdtemp(prefix="nrotor-bench-"), "hex.sqlite")
    t0 = time.perf_counter()
    r = run_study(study, backend="local", workers=args.workers, store=store, progress=True)
    wall = time.perf_counter() - t0
    s = r.stats
    designs, feasible = s["designs"], s["feasible"]
    evals = s["doc_evaluations"] + s["certifications"]
    print(f"\nfull coaxial-hexacopter study, pruning on, {args.workers} local workers "
          f"({'resumed from ' + store if s['resumed'] else 'fresh store'})")
    print(f"  designs (312 x 312 pairs x 5 masses x 3 t_r)  {designs}")
    print(f"  removed by the screening                      {designs - feasible} "
          f"({100 * (designs - feasible) / designs:.1f} %)")
    print(f"  pruned by DOC bounds (of the feasible)        {s['pruned']} "
          f"({100 * s['pruned'] / max(feasible, 1):.2f} %)")
    print(f"  DOC evaluations / certified lower bounds      {s['doc_evaluations']} / {s['certifications']}")
    print(f"  sensitivity evaluations                        {s['computed'] + s['resumed'] - evals}")
    print(f"  screening time                                 {s['screen_s']:.2f} s")
    print(f"  total time                                     {wall:.1f} s  (target <= 600 s)")
    print(f"  designs decided per second                     {designs / wall:,.0f}")
    print(f"  bound violations (reported DOC above its ub)   {s['bound_violations']}")
    per_eval = s["engine_s"] * args.workers / max(s["computed"], 1)
    if args.no_prune_sample:
        from nrotor.design.evaluate_design import GroupTable, evaluate_design, screen
        import itertools
        g = GroupTable.for_study(study)
        combos = np.array(list(itertools.product(range(len(g.ids)), repeat=2)))
        sc = screen(study, g, combos, study.masses_kg[0])
        rng = np.random.default_rng(0)
        pick = rng.choice(np.flatnonzero(sc.feasible), args.no_prune_sample, replace=False)
        t = time.perf_counter()
        for i in pick:
            evaluate_design({"study": study, "groups": g}, {"ids": sc.ids[i].tolist(), "mass_kg": 10.0,
                                                             "t_r": 0.05, "acai": True})
        per_eval = (time.perf_counter() - t) / len(pick)
        how = f"measured on {len(pick)} random feasible designs, one process"
    else:
        how = "projected from the pruned run's engine time per task (includes certifications: pessimistic)"
    proj = feasible * per_eval / args.workers
    print(f"\npruning off (every feasible design gets its DOC): {feasible} DOC evaluations x "
          f"{per_eval:.3f} s / {args.workers} workers = {proj:,.0f} s = {proj / 3600:.1f} h ({how})")
    for sc in r.scenarios:
        w = sc.winner
        print(f"  m = {sc.mass_kg:4g} kg, t_r = {sc.t_r:5g} s: winner {w['ids'] if w else None}, "
              f"DOC {w['doc'] if w else float('nan'):.4g} (certified >= {w['doc_lower'] if w else 0:.4g}), "
              f"{sc.n_feasible} feasible, {sc.n_evaluated} evaluated, {sc.n_pruned} pruned")
    if args.json_out:
        Path(args.json_out).write_text(json.dumps(r.to_dict(all_rows=True)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
