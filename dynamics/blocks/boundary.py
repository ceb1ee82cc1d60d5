"""Boundary blocks: the reservoir and the pump's inlet (effort sources), and the test
bench's signal sources."""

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


def inlet(name: str = "inlet") -> Block:
    """Se: the pressure at the pump's suction port, the input channel ``inlet.pressure``
    (gauge to the reservoir; by default the reservoir's own). It stands for what lies
    between the reservoir and the port: the reservoir's pressurisation, the head, the
    suction line's and filter's losses; a clogged suction filter or an unpressurised
    reservoir at altitude lowers it, and the chambers then fill with vapour
    (:mod:`dynamics.fluid`, :func:`dynamics.blocks.piston_bank.unfilled_volume`)."""
    return Block(
        name=name,
        kind="Inlet",
        content="Se effort source, the scenario's inlet pressure",
        ports=(Port("port", Domain.HYDRAULIC, "pump suction port"),
               Port("pressure", Domain.SIGNAL, "inlet pressure [Pa gauge] (input inlet.pressure)")),
        parameters=(),
        laws=(Law(inlet_pressure, ("e_port", "g_p_in")),),
    )


@jit
def inlet_pressure(s_pressure: float) -> tuple[float, float]:
    """The effort source: the suction port's pressure [Pa gauge] is the input's, also the
    ``p_in`` signal."""
    return s_pressure, s_pressure


def signal_sources(name: str = "bench", pistons: int = 0) -> Block:
    """The test bench's inputs: load cycle, shaft speed, oil temperature, inlet pressure and the fault
    modulation signals. A port with a ``channel`` carries that input channel to the signal
    port it is bonded to; the modulation ports stand for the channels that are added to
    the modulable parameters of the block they are bonded to (``Parameter.modulable``).
    At piston fidelity (``pistons`` > 0) one more per piston carries its own wear."""
    return Block(
        name=name,
        kind="SignalSources",
        content="scenario signals: load-valve opening, shaft speed, oil temperature, inlet pressure, "
                "parameter modulations",
        ports=(
            Port("opening", Domain.SIGNAL, "loading valve opening", channel="load_circuit.opening"),
            Port("speed", Domain.SIGNAL, "shaft speed command", channel="shaft.speed"),
            Port("temperature", Domain.SIGNAL, "oil temperature", channel="fluid.temperature"),
            Port("inlet", Domain.SIGNAL, "suction-port pressure", channel="inlet.pressure"),
            Port("friction", Domain.SIGNAL, "compensator breakaway modulation"),
            Port("edges", Domain.SIGNAL, "compensator edge-radius modulation"),
            Port("wear", Domain.SIGNAL, "leakage gap modulation"),
            Port("cradle", Domain.SIGNAL, "cradle friction modulation"),
            *(Port(f"wear_{k}", Domain.SIGNAL, f"gap modulation of piston {k} alone")
              for k in range(1, pistons + 1)),
        ),
        parameters=(),
    )
