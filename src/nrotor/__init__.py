"""nrotor: model, simulate, control, evaluate and optimise n-rotor multicopters.

Implements Sidea, Brogaard, Andersen & Ravn (2015), "General model and control
of an n rotor helicopter" (seed 000), and Du & Quan (2019), "Optimization of
multicopter propulsion system based on degree of controllability" (seed 002).
See ``docs/`` for the equations, conventions and validation.

The package is layered (imports go downwards only, checked by ``lint-imports``)::

    cli/             the ``nrotor`` command
    report/          plots and HTML reports
    design/          catalogues, studies, screening, search, engine, store, Pareto
    analysis/        closed-loop simulation, performance evaluation, gain tuning, identification
    control/         discrete controllers, loop transfer functions, gain tuning
    controllability/ DOC (N-step and continuous), ACAI, Gramian
    model/           vehicle, effectiveness matrix and distributors, trim, propulsion physics,
                     rotor and rigid-body dynamics, sensors, linear models; components/
    io/              errors, unit-suffixed fields, units

The names a user needs are here, at the top level::

    from nrotor import load_vehicle, evaluate, simulate, tune, linear_model, doc, acai, run_study

They are imported on first use, so ``import nrotor`` stays quick.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

from .io.errors import InputError  # noqa: E402
from .model.vehicle import Rotor, Vehicle, load_vehicle  # noqa: E402

#: public name -> module that defines it (imported on first attribute access, PEP 562)
_LAZY = {
    "evaluate": "nrotor.analysis.performance",
    "simulate": "nrotor.analysis.simulation",
    "tune": "nrotor.analysis.tuning",
    "linear_model": "nrotor.model.linear",
    "doc": "nrotor.controllability",
    "acai": "nrotor.controllability",
    "run_study": "nrotor.design.optimize",
}

__all__ = ["InputError", "Rotor", "Vehicle", "load_vehicle", "__version__", *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'nrotor' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
