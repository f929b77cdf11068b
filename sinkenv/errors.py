"""Errors every sinkage backend raises (kept free of heavy imports)."""


class SimulationError(RuntimeError):
    """A numerical blow-up (NaN, runaway velocity) detected during a simulation."""


class SlopeFailure(SimulationError):
    """The slope is beyond what the sand holds (the bed avalanched, or the model's slope law
    leaves no bearing): there is no sinkage to report."""
