"""Boundary blocks: the reservoir (effort source) and the test bench's signal sources."""

from __future__ import annotations

from ..bondgraph import Block, Domain, Port


def reservoir(name: str = "reservoir") -> Block:
    """Se: the reservoir at 0 Pa gauge, reference of every pressure in the model."""
    return Block(
        name=name,
        kind="Reservoir",
        content="Se effort source, 0 Pa gauge",
        ports=(Port("port", Domain.HYDRAULIC, "reservoir pressure"),),
        parameters=(),
    )


def signal_sources(name: str = "bench") -> Block:
    """The test bench's inputs: load cycle, shaft speed, oil temperature and the fault modulation signals."""
    return Block(
        name=name,
        kind="SignalSources",
        content="scenario signals: load-valve opening, shaft speed, oil temperature, parameter modulations",
        ports=(
            Port("opening", Domain.SIGNAL, "loading valve opening"),
            Port("speed", Domain.SIGNAL, "shaft speed command"),
            Port("temperature", Domain.SIGNAL, "oil temperature"),
            Port("friction", Domain.SIGNAL, "compensator breakaway modulation"),
            Port("edges", Domain.SIGNAL, "compensator edge-radius modulation"),
            Port("wear", Domain.SIGNAL, "leakage gap modulation"),
            Port("cradle", Domain.SIGNAL, "cradle friction modulation"),
        ),
        parameters=(),
    )
