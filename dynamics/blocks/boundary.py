"""Boundary blocks: the reservoir (effort source) and the test bench's signal sources."""

from __future__ import annotations

from .._jit import jit
from ..bondgraph import Block, Domain, Law, Port


def reservoir(name: str = "reservoir") -> Block:
    """Se: the reservoir at 0 Pa gauge, reference of every pressure in the model."""
    return Block(
        name=name,
        kind="Reservoir",
        content="Se effort source, 0 Pa gauge",
        ports=(Port("port", Domain.HYDRAULIC, "reservoir pressure"),),
        parameters=(),
        laws=(Law(reservoir_pressure, ("e_port",)),),
    )


@jit
def reservoir_pressure() -> float:
    """The effort source: the reservoir's pressure, 0 Pa gauge by definition."""
    return 0.0


def signal_sources(name: str = "bench", pistons: int = 0) -> Block:
    """The test bench's inputs: load cycle, shaft speed, oil temperature and the fault
    modulation signals. A port with a ``channel`` carries that input channel to the signal
    port it is bonded to; the modulation ports stand for the channels that are added to
    the modulable parameters of the block they are bonded to (``Parameter.modulable``).
    At piston fidelity (``pistons`` > 0) one more per piston carries its own wear."""
    return Block(
        name=name,
        kind="SignalSources",
        content="scenario signals: load-valve opening, shaft speed, oil temperature, parameter modulations",
        ports=(
            Port("opening", Domain.SIGNAL, "loading valve opening", channel="load_circuit.opening"),
            Port("speed", Domain.SIGNAL, "shaft speed command", channel="shaft.speed"),
            Port("temperature", Domain.SIGNAL, "oil temperature", channel="fluid.temperature"),
            Port("friction", Domain.SIGNAL, "compensator breakaway modulation"),
            Port("edges", Domain.SIGNAL, "compensator edge-radius modulation"),
            Port("wear", Domain.SIGNAL, "leakage gap modulation"),
            Port("cradle", Domain.SIGNAL, "cradle friction modulation"),
            *(Port(f"wear_{k}", Domain.SIGNAL, f"gap modulation of piston {k} alone")
              for k in range(1, pistons + 1)),
        ),
        parameters=(),
    )
