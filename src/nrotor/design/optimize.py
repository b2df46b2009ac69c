"""Algorithm 1 of seed 002 at catalogue scale: screening, pruning by bounds, top-k, Pareto, sensitivity.

Seed 002 Algorithm 1 enumerates every parameter set ``gamma`` of the data sheets
(steps 1-3, 7), evaluates the model and its DOC (steps 4-6) and keeps the
largest (step 8).  :func:`run_study` does exactly that -- with ``prune=False``
every design that passes the screening gets its DOC -- and, by default, the
same answer with far fewer DOC evaluations:

1. **Screening** (vectorised, :func:`nrotor.design.evaluate_design.screen`):
   size, hover trim, hover throttle, current chain, currents and endurance for
   every design of every mass at once; only feasible designs go on.
2. **Bounds.** Every feasible design gets an upper bound ``ub`` of its DOC:
   first the closed-form ``xi_1`` bound (:func:`~.evaluate_design.xi1_bound`),
   then, as designs are evaluated, the ratio ``h_Reach(d)/|e^{A^T t_r} d|`` at
   the nearest-boundary directions ``d`` of the evaluated designs (a growing
   library; :func:`~.evaluate_design.reach_bound`, exact closed forms, numba).
3. **Branch and bound** in rounds: each round evaluates the designs with the
   largest ``ub`` that are still open, certifies (exact inner-zonotope lower
   bound, :func:`nrotor.controllability.doc` with ``certify``) the current
   top-k, and **prunes** every design whose ``ub`` lies below the k-th best
   certified lower bound: such a design cannot be among the top k, so it needs
   no DOC.  The rounds of all scenarios (mass x t_r) share one engine call, so
   the local process pool or the Dask cluster starts once per round.
4. **Pareto front** over the study's objectives among the evaluated designs,
   made exact by evaluating every pruned design that no certified design
   dominates for sure (its DOC upper bound below their certified lower bound,
   and no better in the other objectives).
5. **Sensitivity** of the winners to ``t_r`` and to the hover-trim choice.

Every DOC evaluation is an engine task (:func:`nrotor.design.engine.run_tasks`):
local processes by default, Dask with a scheduler address, results streamed to
a :class:`~nrotor.design.store.ResultStore` keyed by scenario, design and kind,
so a killed run resumes where it stopped (the rounds are a deterministic
function of the stored results, so the resumed run asks for the same tasks).

Why pruning cannot change the answer: a pruned design ``d`` has a true DOC at
most ``ub_d`` and, as checked for every evaluated design (``bound_violations``
in the statistics), a reported DOC at most ``ub_d``; ``ub_d`` is below the
certified lower bound -- hence below the DOC -- of k evaluated designs, so ``d``
ranks below all of them.  Tested against ``prune=False`` runs.

Examples
--------
Seed 002 Table 4, configuration 5 (a 10 kg quadcopter on group 298):

>>> s = study_from_dict({"layout": {"kind": "star", "n_outer": 4}, "mass": {"targets_kg": [10.0]},
...     "search": {"mode": "list", "designs": [[298]]}, "doc": {"recovery_times_s": [0.05]}})
>>> r = run_study(s, backend="serial", progress=False)
>>> w = r.scenarios[0].winner
>>> w["ids"], w["doc"] > 0, round(w["hover_throttle"], 3) < 1
([298], True, True)
"""

from __future__ import annotations

import hashlib
import itertools
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..io.errors import InputError
from .engine import run_tasks
from .evaluate_design import GroupTable, Screening, evaluate_design, reach_bound, screen
from .pareto import pareto_mask
from .store import ResultStore
from .study import OBJECTIVE_SENSES, Study, load_study, study_from_dict

__all__ = ["run_study", "StudyResult", "ScenarioResult", "study_key"]

#: designs evaluated per scenario and round (a trade-off: larger rounds waste DOCs, smaller ones
#: learn bounds sooner but start the engine more often)
ROUND_SIZE = 24
#: at most this many nearest-boundary directions in a scenario's bound library
LIBRARY_SIZE = 32


def study_key(study: Study, groups: GroupTable) -> str:
    """Fingerprint of the study and its catalogue (a store belongs to exactly one)."""
    from .evaluate_design import CERTIFY_OPTIONS
    h = hashlib.sha256(study.fingerprint().encode())
    h.update(groups.table.to_csv(index=False).encode())
    h.update(repr(sorted(CERTIFY_OPTIONS.items())).encode())      # the lower bounds depend on them
    return h.hexdigest()[:20]


def _ids_str(ids) -> str:
    return "-".join(str(int(i)) for i in ids)


# ----------------------------------------------------------------------------- results
@dataclass
class ScenarioResult:
    """One (mass, t_r) of a study: Algorithm 1's answer and what it took.

    ``rows`` has one dict per evaluated design (ids, DOC, its bounds, objectives),
    best first; ``winner`` is ``rows[0]`` restricted to feasible designs (``None``
    when nothing is feasible); ``top`` the first ``top_k``; ``front`` the
    Pareto-optimal rows.
    """

    mass_kg: float | None
    t_r: float
    n_designs: int
    n_feasible: int
    screen_reasons: dict
    n_evaluated: int
    n_pruned: int
    n_certified: int
    winner: dict | None
    top: list
    front: list
    rows: list = field(repr=False, default_factory=list)

    def to_dict(self, all_rows: bool = False) -> dict:
        d = {k: getattr(self, k) for k in ("mass_kg", "t_r", "n_designs", "n_feasible", "screen_reasons",
                                           "n_evaluated", "n_pruned", "n_certified", "winner", "top",
                                           "front")}
        if all_rows:
            d["rows"] = self.rows
        return _json(d)


@dataclass
class StudyResult:
    """Everything :func:`run_study` found (``to_dict()`` is JSON-safe)."""

    study: Study
    scenarios: list
    sensitivity: dict
    stats: dict
    store_path: str | None

    def scenario(self, mass_kg: float | None, t_r: float) -> ScenarioResult:
        for s in self.scenarios:
            if (mass_kg is None or s.mass_kg is None or abs(s.mass_kg - mass_kg) < 1e-12) and \
                    abs(s.t_r - t_r) < 1e-15:
                return s
        raise KeyError((mass_kg, t_r))

    def to_dict(self, all_rows: bool = False) -> dict:
        return _json({"study": self.study.to_dict(), "scenarios": [s.to_dict(all_rows) for s in self.scenarios],
                      "sensitivity": self.sensitivity, "stats": self.stats, "store": self.store_path})

    def table(self) -> str:
        """The ranked tables as text (what ``nrotor optimize`` prints)."""
        lines = [f"study {self.study.name}: {self.stats.get('designs', 0)} designs, "
                 f"{self.stats.get('feasible', 0)} feasible, {self.stats.get('doc_evaluations', 0)} DOC "
                 f"evaluations, {self.stats.get('pruned', 0)} pruned by bounds"]
        nd = self.study.n_groups
        head = "  rank  " + "  ".join(f"id_{g + 1:<3d}" for g in range(nd)) + \
            "       DOC      lower   hover_min  payload_kg  feasible"
        for s in self.scenarios:
            m = "from parts" if s.mass_kg is None else f"{s.mass_kg:g} kg"
            lines.append("")
            lines.append(f"mass {m}, t_r = {s.t_r:g} s: {s.n_feasible}/{s.n_designs} pass the screening, "
                         f"{s.n_evaluated} evaluated, {s.n_pruned} pruned")
            lines.append(head)
            for i, r in enumerate(s.top):
                ids = "  ".join(f"{v:<6d}" for v in r["ids"])
                lines.append(f"  {i + 1:>4d}  {ids}  {r['doc']:10.4g} {r.get('doc_lower', 0.0) or 0.0:10.4g}"
                             f"  {r['hover_endurance_min']:9.2f}  {r['payload_kg']:10.2f}  "
                             f"{'yes' if r['feasible'] else 'no (' + r['reason'] + ')'}")
        return "\n".join(lines)


def _json(obj):
    from ..controllability.result import json_safe
    return json_safe(obj)


# ----------------------------------------------------------------------------- the study
@dataclass
class _Scenario:
    key: str
    mass: float | None
    t_r: float
    sc: Screening                 # designs of this mass
    cand: np.ndarray              # indices into sc of the designs to rank (feasible, or all modellable)
    ub: np.ndarray                # upper bound per candidate
    lib: list = field(default_factory=list)
    results: dict = field(default_factory=dict)     # cand position -> result dict
    certified: dict = field(default_factory=dict)   # cand position -> lower bound
    pruned_by_bound: int = 0


def _combos(study: Study, groups: GroupTable) -> np.ndarray:
    src = study.source
    if study.mode == "list":
        rows = [groups.index(list(d), field="search.designs", file=src) for d in study.designs]
        return np.array(rows, dtype=np.int64).reshape(len(rows), study.n_groups)
    per = []
    for g, ids in enumerate(study.group_ids):
        if ids:
            per.append(groups.index(list(ids), field=f"catalogue.ids_{g + 1}" if len(set(study.group_ids)) > 1
                                    else "catalogue.ids", file=src))
        else:
            per.append(np.arange(len(groups.ids)))
    return np.array(list(itertools.product(*per)), dtype=np.int64).reshape(-1, study.n_groups)


def run_study(study: Study | str | Path | dict, *, backend: Any = "local", store: str | Path | None = None,
              prune: bool = True, steps: int | None = None, workers: int | None = None,
              progress: bool = True, overwrite: bool = False, chunk_size: int = 2) -> StudyResult:
    """Run a study: Algorithm 1 with screening, pruning, top-k, Pareto and sensitivity.

    Parameters
    ----------
    study : Study, path of a study TOML, or dict
    backend : {"local", "serial"}, a Dask scheduler address ``tcp://HOST:PORT`` or a ``distributed.Client``
    store : path, optional
        SQLite results store (default: a temporary file, i.e. no resume).
    prune : bool
        Prune by bounds (default).  ``False`` evaluates every feasible design (Algorithm 1 literally).
    steps : int, optional
        Override the study's DOC (``None``: the study's; N: exact N-step DOC).
    workers : int, optional
        Local processes (default: CPU count).
    progress : bool
        Progress bar with rate and ETA on stderr.
    overwrite : bool
        Empty a store that belongs to another study instead of refusing it.
    chunk_size : int
        Designs per engine unit of work.

    Returns
    -------
    StudyResult
    """
    t0 = time.perf_counter()
    if isinstance(study, (str, Path)):
        study = load_study(study)
    elif isinstance(study, dict):
        study = study_from_dict(study)
    if steps is not None:
        from dataclasses import replace
        if not (isinstance(steps, int) and 1 <= steps <= 50):
            raise InputError("must be an integer in 1..50", field="--steps", value=steps)
        study = replace(study, steps=steps)
    if isinstance(backend, str) and backend not in ("serial", "local") and \
            backend.split("://", 1)[0] not in ("tcp", "tls", "inproc", "ucx", "ws", "wss"):
        raise InputError("must be 'serial', 'local' or a Dask scheduler address like tcp://HOST:PORT",
                         field="scheduler", value=backend)
    groups = GroupTable.for_study(study)
    combos = _combos(study, groups)
    fp = study_key(study, groups) + ("" if prune else ":noprune")
    tmpdir = None
    if store is None:
        import tempfile
        tmpdir = tempfile.mkdtemp(prefix="nrotor-study-")
        store = Path(tmpdir) / "results.sqlite"
    st = ResultStore(store, fp, overwrite=overwrite)
    context = {"study": study, "groups": groups}
    stats: dict[str, Any] = {"designs": 0, "feasible": 0, "doc_evaluations": 0, "certifications": 0,
                             "pruned": 0, "rounds": 0, "engine_s": 0.0, "computed": 0, "resumed": 0,
                             "bound_violations": 0, "backend": None, "prune": prune}
    try:
        t_s = time.perf_counter()
        masses = [None] if study.from_parts else list(study.masses_kg)
        screens = {m: screen(study, groups, combos, m) for m in masses}
        stats["screen_s"] = time.perf_counter() - t_s
        scen: list[_Scenario] = []
        for m in masses:
            sc = screens[m]
            if study.mode == "list":
                cand = np.flatnonzero(sc.feasible | np.isin(sc.reason, ("endurance", "motor_current",
                                                                       "battery_current")))
            else:
                cand = np.flatnonzero(sc.feasible)
            for t_r in study.recovery_times_s:
                ub = np.full(len(cand), np.inf)
                if len(cand):
                    from .evaluate_design import xi1_bound
                    ub = xi1_bound(sc.k[cand], sc.a_f[cand], sc.b_sigma[cand], sc.sigma_ss[cand], t_r)
                key = ("parts" if m is None else f"m{m:g}") + f":t{t_r:g}"
                scen.append(_Scenario(key, m, t_r, sc, cand, ub))
            stats["designs"] += len(sc)
            stats["feasible"] += int(sc.feasible.sum())
        stats["designs"] *= len(study.recovery_times_s)
        stats["feasible"] *= len(study.recovery_times_s)
        if study.mode == "list":
            prune = False       # a short list of given designs: every one is evaluated and reported
            stats["prune"] = False
        _branch_and_bound(study, scen, st, context, backend, workers, progress, chunk_size, prune, stats)
        _pareto_phase(study, scen, st, context, backend, workers, progress, chunk_size, prune, stats)
        results = [_scenario_result(study, s) for s in scen]
        stats["pruned"] = sum(r.n_pruned for r in results)
        sens = _sensitivity(study, results, st, context, backend, workers, progress, chunk_size, stats)
    finally:
        st.close()
    stats["total_s"] = time.perf_counter() - t0
    stats["designs_per_s"] = stats["feasible"] / stats["total_s"] if stats["total_s"] > 0 else float("nan")
    return StudyResult(study, results, sens, stats, None if tmpdir else str(store))


def _run(tasks, st, context, backend, workers, progress, chunk_size, stats, what):
    if not tasks:
        return {}
    t = time.perf_counter()
    s = run_tasks(tasks, evaluate_design, context, st, backend=backend, workers=workers,
                  chunk_size=chunk_size, progress=progress, description=what)
    stats["engine_s"] += time.perf_counter() - t
    stats["computed"] += s.computed
    stats["resumed"] += s.already_done
    stats["backend"] = s.backend
    stats["rounds"] += 1
    want = {k for k, _ in tasks}
    return {k: r for k, _, r in st.rows() if k in want}


def _payload(s: _Scenario, pos: int, certify: bool, acai: bool = True, **extra) -> dict:
    i = int(s.cand[pos])
    p = {"ids": [int(v) for v in s.sc.ids[i]], "mass_kg": s.mass, "t_r": s.t_r, "certify": certify,
         "acai": acai}
    p.update(extra)
    return p


def _task_key(s: _Scenario, pos: int, kind: str) -> str:
    return f"{s.key}:{_ids_str(s.sc.ids[int(s.cand[pos])])}:{kind}"


def _threshold(s: _Scenario, k: int) -> float:
    low = sorted(s.certified.values(), reverse=True)
    return low[k - 1] if len(low) >= k else -math.inf


def _update_bounds(s: _Scenario, new_dirs: list, study: Study, threshold: float = -math.inf):
    """Tighten the bounds of the open designs with the new directions.

    Designs already below ``threshold`` stay pruned whatever their bound (the threshold only
    rises), so only the others are recomputed."""
    if not new_dirs:
        return
    s.lib.extend(new_dirs)
    s.lib = s.lib[-LIBRARY_SIZE:]
    done = np.zeros(len(s.cand), dtype=bool)
    if s.results:
        done[np.fromiter(s.results.keys(), dtype=np.int64)] = True
    open_ = np.flatnonzero(~done & (s.ub >= threshold))
    if len(open_) == 0:
        return
    idx = s.cand[open_]
    b = reach_bound(s.sc.k[idx], s.sc.a_f[idx], s.sc.b_sigma[idx], s.sc.sigma_ss[idx], s.t_r,
                    np.array(new_dirs))
    s.ub[open_] = np.minimum(s.ub[open_], b)


def _absorb(tasks, meta, out, study: Study, stats: dict) -> dict[int, list]:
    """Record one round's finished tasks; returns the new reach directions per scenario (by id)."""
    new_dirs: dict[int, list] = {}
    for (key, _), (s, p, kind) in zip(tasks, meta):
        res = out[key]
        if kind == "doc":
            stats["doc_evaluations"] += 1
            _record(s, p, res, stats, "doc")
            if study.steps is not None:
                s.certified[p] = res["doc_lower"]
            if res.get("reach_direction"):
                new_dirs.setdefault(id(s), []).append(res["reach_direction"])
        else:
            stats["certifications"] += 1
            _record(s, p, res, stats, "cert")
    return new_dirs


def _record(s: _Scenario, pos: int, res: dict, stats: dict, kind: str):
    if "error" in res:
        raise InputError(f"evaluation failed: {res['error']}", field="design",
                         value=[int(v) for v in s.sc.ids[int(s.cand[pos])]])
    if kind == "doc":
        s.results[pos] = res
        if res["doc"] > s.ub[pos] * (1 + 1e-9):
            stats["bound_violations"] += 1
            stats["bound_violation_max"] = max(stats.get("bound_violation_max", 0.0), res["doc"] / s.ub[pos] - 1)
    else:
        s.certified[pos] = min(res["doc_lower"], s.results.get(pos, res)["doc"])


def _branch_and_bound(study, scen, st, context, backend, workers, progress, chunk_size, prune, stats):
    k = study.top_k
    while True:
        tasks, meta = [], []
        # fewer scenarios still open -> larger batches for them (one engine start per round)
        active = sum(1 for s in scen if np.any(s.ub[[p for p in range(len(s.cand)) if p not in s.results]]
                                               >= (_threshold(s, k) if prune else -math.inf)))
        size = ROUND_SIZE * min(4, max(1, len(scen) // max(active, 1)))
        for s in scen:
            thr = _threshold(s, k) if prune else -math.inf
            done = np.zeros(len(s.cand), dtype=bool)
            if s.results:
                done[np.fromiter(s.results.keys(), dtype=np.int64)] = True
            open_ = np.flatnonzero(~done & (s.ub >= thr))
            if prune:
                order = np.lexsort((open_, -s.ub[open_]))      # largest bound first, ties by position
                batch = [int(p) for p in open_[order[:size]]]
            else:
                batch = [int(p) for p in open_]
            for p in batch:
                tasks.append((_task_key(s, p, "doc"), _payload(s, p, certify=study.steps is not None)))
                meta.append((s, p, "doc"))
            if prune and study.steps is None:
                # certify the current top-k by value (lower bounds drive the pruning)
                ranked = sorted(s.results, key=lambda p: (-s.results[p]["doc"], p))[:k]
                for p in ranked:
                    if p not in s.certified:
                        tasks.append((_task_key(s, p, "cert"), _payload(s, p, certify=True)))
                        meta.append((s, p, "cert"))
        if not tasks:
            break
        stats.setdefault("round_log", []).append(
            {"tasks": len(tasks), "certify": sum(1 for m in meta if m[2] == "cert")})
        out = _run(tasks, st, context, backend, workers, progress, chunk_size, stats, "DOC")
        new_dirs = _absorb(tasks, meta, out, study, stats)
        if prune:
            for s in scen:
                _update_bounds(s, new_dirs.get(id(s), []), study, _threshold(s, k))
    for s in scen:
        thr = _threshold(s, k) if prune else -math.inf
        s.pruned_by_bound = sum(1 for p in range(len(s.cand)) if p not in s.results and s.ub[p] < thr)


def _objective_values(study: Study, s: _Scenario, positions, use_bound: bool) -> np.ndarray:
    cols = []
    for name in study.pareto:
        if name == "doc":
            cols.append([s.ub[p] if use_bound else s.results[p]["doc"] for p in positions])
        elif name == "acai":
            cols.append([s.results[p].get("acai", np.nan) if p in s.results else np.inf for p in positions])
        else:
            arr = {"hover_endurance_min": s.sc.hover_endurance_min, "payload_kg": s.sc.payload_kg,
                   "mass_kg": s.sc.mass_kg}[name]
            cols.append([arr[int(s.cand[p])] for p in positions])
    return np.array(cols, dtype=float).T.reshape(len(positions), len(study.pareto))


def _pareto_phase(study, scen, st, context, backend, workers, progress, chunk_size, prune, stats):
    """Evaluate every pruned design that no certified design dominates for sure."""
    if not prune or any(o not in ("doc", "hover_endurance_min", "payload_kg", "mass_kg") for o in study.pareto):
        return          # without a bound for an objective (acai) the front is over the evaluated designs
    senses = [OBJECTIVE_SENSES[o] for o in study.pareto]
    sign = np.array([1.0 if x == "max" else -1.0 for x in senses])
    doc_col = list(study.pareto).index("doc")
    for _ in range(50):
        tasks, meta = [], []
        for s in scen:
            feas = [p for p in s.results if s.sc.feasible[int(s.cand[p])]]
            open_ = [p for p in range(len(s.cand)) if p not in s.results and s.sc.feasible[int(s.cand[p])]]
            if not open_ or not feas:
                continue
            ev = _objective_values(study, s, feas, False)
            front = [feas[i] for i in np.flatnonzero(pareto_mask(ev, senses))]
            need_cert = [p for p in front if p not in s.certified]
            for p in need_cert:
                tasks.append((_task_key(s, p, "cert"), _payload(s, p, certify=True)))
                meta.append((s, p, "cert"))
            if need_cert and study.steps is None:
                continue
            cert = [p for p in front if p in s.certified]
            cv = _objective_values(study, s, cert, False) * sign
            cv[:, doc_col] = [s.certified[p] for p in cert]
            ov = _objective_values(study, s, open_, True) * sign
            keep = []
            for j, p in enumerate(open_):
                ge = np.all(cv >= ov[j], axis=1)
                gt = np.any(cv > ov[j], axis=1)
                if not np.any(ge & gt):
                    keep.append(p)
            keep.sort(key=lambda p: (-s.ub[p], p))
            for p in keep[:4 * ROUND_SIZE]:
                tasks.append((_task_key(s, p, "doc"), _payload(s, p, certify=study.steps is not None)))
                meta.append((s, p, "doc"))
        if not tasks:
            break
        out = _run(tasks, st, context, backend, workers, progress, chunk_size, stats, "Pareto")
        _absorb(tasks, meta, out, study, stats)


def _row(study: Study, s: _Scenario, p: int) -> dict:
    i = int(s.cand[p])
    sc = s.sc
    r = s.results[p]
    g = [int(v) for v in sc.ids[i]]
    return {"ids": g, "doc": float(r["doc"]), "doc_lower": float(s.certified.get(p, 0.0)),
            "doc_upper_bound": float(s.ub[p]), "acai": r.get("acai"),
            "hover_endurance_min": float(sc.hover_endurance_min[i]), "payload_kg": float(sc.payload_kg[i]),
            "mass_kg": float(sc.mass_kg[i]), "hover_throttle": float(sc.hover_throttle[i]),
            "arm_length_m": float(sc.arm_length_m[i]), "diameter_m": float(sc.diameter_m[i]),
            "feasible": bool(sc.feasible[i]), "reason": str(sc.reason[i]),
            "sigma_ss": r.get("sigma_ss"), "direction": r.get("direction")}


def _scenario_result(study: Study, s: _Scenario) -> ScenarioResult:
    rows = [_row(study, s, p) for p in s.results]
    rows.sort(key=lambda r: (not r["feasible"], -r["doc"], r["ids"]))
    feas = [r for r in rows if r["feasible"]]
    front = []
    if feas:
        vals = np.array([[r[o] if r[o] is not None else np.nan for o in study.pareto] for r in feas], dtype=float)
        mask = pareto_mask(vals, [OBJECTIVE_SENSES[o] for o in study.pareto])
        front = [r for r, m in zip(feas, mask) if m]
        front.sort(key=lambda r: -r["doc"])
    top = rows[:study.top_k] if study.mode == "list" else feas[:study.top_k]
    reasons: dict[str, int] = {}
    for x in s.sc.reason.tolist():
        if x:
            reasons[x] = reasons.get(x, 0) + 1
    # every candidate without a DOC was pruned by a bound (in the B&B or the Pareto phase)
    return ScenarioResult(s.mass, s.t_r, len(s.sc), int(s.sc.feasible.sum()), reasons, len(s.results),
                          len(s.cand) - len(s.results), len(s.certified), feas[0] if feas else None, top, front, rows)


def _sensitivity(study, results, st, context, backend, workers, progress, chunk_size, stats) -> dict:
    """DOC of the winners (and the study's listed designs) over t_r, and under each hover trim."""
    out: dict[str, Any] = {"recovery_times": [], "trims": []}
    masses = sorted({r.mass_kg for r in results}, key=lambda m: -1 if m is None else m)
    tasks, meta = [], []
    times = study.sensitivity_recovery_times_s
    for m in masses:
        designs = [tuple(d) for d in study.sensitivity_designs]
        for r in results:
            if r.mass_kg == m and r.winner is not None and tuple(r.winner["ids"]) not in designs:
                designs.append(tuple(r.winner["ids"]))
        tag = "parts" if m is None else f"m{m:g}"
        for d in designs:
            for t in times:
                key = f"sens:{tag}:t{t:g}:{_ids_str(d)}"
                tasks.append((key, {"ids": list(d), "mass_kg": m, "t_r": t, "certify": False}))
                meta.append(("t", m, d, t, None))
        for r in results:
            if r.mass_kg != m or not r.top:
                continue
            for trim in study.sensitivity_trims:
                for row in r.top[:3]:
                    d = tuple(row["ids"])
                    key = f"sens:{tag}:t{r.t_r:g}:{_ids_str(d)}:{trim}"
                    tasks.append((key, {"ids": list(d), "mass_kg": m, "t_r": r.t_r, "certify": False,
                                        "trim": trim}))
                    meta.append(("trim", m, d, r.t_r, trim))
    if not tasks:
        return out
    res = _run(tasks, st, context, backend, workers, progress, chunk_size, stats, "sensitivity")
    for (key, _), (kind, m, d, t, trim) in zip(tasks, meta):
        r = res[key]
        entry = {"mass_kg": m, "ids": list(d), "t_r": t, "doc": r.get("doc"), "error": r.get("error")}
        if kind == "t":
            out["recovery_times"].append(entry)
        else:
            entry["trim"] = trim
            out["trims"].append(entry)
    return out
