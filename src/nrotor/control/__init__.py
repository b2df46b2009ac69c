"""Seed 000 attitude control: discrete blocks, cascaded loops, linear loops, gain tuning, step metrics.

See ``docs/control_seed000.md``.  Main entry points::

    from nrotor.control import CascadeConfig, loop_tfs, select_gains, step_metrics
"""

from .cascade import LOOPS, CascadeConfig, CascadeController, LoopGains, cascade_step
from .gains import GainSelection, LoopSelection, select_gains, scale_gains
from .discrete import SAMPLE_RATE_HZ, DiscreteTF, derivative_block, gain_block, integral_block
from .metrics import StepMetrics, step_metrics
from .plant import LinearPlant, LoopTF, linear_plant, loop_tfs

__all__ = ["LOOPS", "CascadeConfig", "CascadeController", "LoopGains", "cascade_step", "GainSelection",
           "LoopSelection", "select_gains", "scale_gains", "SAMPLE_RATE_HZ", "DiscreteTF", "derivative_block",
           "gain_block", "integral_block", "StepMetrics", "step_metrics", "LinearPlant", "LoopTF", "linear_plant",
           "loop_tfs"]
