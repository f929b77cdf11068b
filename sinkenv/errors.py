"""Errors every sinkage backend raises (kept free of heavy imports)."""


class SimulationError(RuntimeError):
    """A numerical blow-up (NaN, runaway velocity) or an edge of the model (clipping, the
    gripper at the sandbox floor) reached during a simulation.

    ``partial``: what the run had measured before it stopped, or None. On the bench it is a
    :class:`~sinkenv.bench.simulation.BenchResult` whose curve ends at the last load recorded
    before the stop (``extras["partial"]`` True, ``extras["stopped"]`` the reason), so a
    campaign keeps the loads a footprint did reach: nothing already computed is lost."""

    def __init__(self, *args, partial=None):
        super().__init__(*args)
        self.partial = partial


class SlopeFailure(SimulationError):
    """The slope is beyond what the sand holds (the bed avalanched, or the model's slope law
    leaves no bearing): there is no sinkage to report."""
