"""Notebook display: short reprs and HTML tables with units for the result objects (issue 10 item 7)."""

from pathlib import Path

import nrotor
from nrotor.controllability import doc
from nrotor.design.optimize import run_study

EX = Path(__file__).resolve().parents[1] / "examples"


def test_evaluation_and_doc_display():
    ev = nrotor.evaluate(nrotor.load_vehicle(EX / "reference_quad.toml"))
    r = repr(ev)
    assert r.startswith("<Evaluation reference_quad") and "min at throttle 0.553" in r and len(r) < 200
    h = ev._repr_html_()
    assert "<table>" in h and "<td>hover time</td>" in h and "<td>min</td>" in h and "15.53" in h
    import numpy as np
    d = doc(np.array([[0.0]]), np.array([[1.0]]), -1.0, 1.0, 1.0)
    assert repr(d).startswith("<DocResult 1 ") and "t_r = 1 s" in repr(d)
    assert "<td>recovery time</td><td>1</td><td>s</td>" in d._repr_html_()


def test_simulation_and_study_display():
    sim = nrotor.simulate(nrotor.load_vehicle(EX / "mikrokopter_quad.toml"), "seed-fig7", duration=2.0)
    assert repr(sim).startswith("<SimulationResult seed-fig7") and "<th>rise 10-90 %, s</th>" in sim._repr_html_()
    st = run_study(EX / "quadcopter_table4_study.toml", backend="serial", progress=False)
    r = repr(st)
    assert "quadcopter, seed 002 Table 4" in r and "first winner: 296" in r
    assert "<th>hover, min</th>" in st._repr_html_()
