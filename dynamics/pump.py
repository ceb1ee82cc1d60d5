"""The helicopter supply pump as an assembly of bonded blocks (structure by topology).

``build_pump()`` returns the :class:`~dynamics.bondgraph.Assembly`: the blocks of
the pump, the 0-junctions (common pressure nodes) and 1-junctions (common motion)
that join them, the bonds, and the flow sensors. :mod:`dynamics.assemble` writes the
compiled equations (:mod:`dynamics.model`) from it.
"""

from __future__ import annotations

from .blocks import (boundary, case_volume, compensator, leakage_gaps, load_circuit,
                     outlet_volume, piston_bank, rate_piston, relief_valve, shaft,
                     stroking_piston, swashplate)
from . import fluid
from .bondgraph import Assembly, Bond, Domain, Junction

H = Domain.HYDRAULIC
R = Domain.ROTATION


def build_pump() -> Assembly:
    """The default pump: 9 pistons, pressure compensated, on the paper's test bench."""
    blocks = [
        fluid.block(), shaft.block(), piston_bank.block(), swashplate.block(),
        stroking_piston.block(), rate_piston.block(), compensator.block(),
        leakage_gaps.block(), case_volume.block(), outlet_volume.block(),
        load_circuit.block(), relief_valve.block(), boundary.reservoir(),
        boundary.signal_sources(),
    ]
    junctions = [
        Junction("supply", "0", H, "pump outlet node: p_out"),
        Junction("control", "0", H, "stroking-piston chamber node: p_control"),
        Junction("case_node", "0", H, "pump case node: p_case"),
        Junction("tank", "0", H, "reservoir node: 0 Pa gauge"),
        Junction("tilt", "1", R, "common tilt rate of the swashplate"),
    ]
    bonds = [Bond(a, b) for a, b in (
        ("shaft.barrel", "piston_bank.rotation"),
        ("piston_bank.outlet", "supply"), ("outlet.port", "supply"),
        ("load_circuit.inlet", "supply"), ("relief.inlet", "supply"),
        ("compensator.pressure", "supply"), ("leakage.high", "supply"),
        ("compensator.load", "control"), ("stroking_piston.chamber", "control"),
        ("compensator.return", "case_node"), ("leakage.case", "case_node"),
        ("stroking_piston.case", "case_node"),
        ("case.port", "case_node"),
        ("piston_bank.inlet", "tank"), ("leakage.low", "tank"), ("case.drain", "tank"),
        ("load_circuit.outlet", "tank"), ("relief.outlet", "tank"), ("reservoir.port", "tank"),
        ("swashplate.tilt", "tilt"), ("piston_bank.swash", "tilt"),
        ("stroking_piston.tilt", "tilt"), ("rate_piston.tilt", "tilt"),
        ("bench.opening", "load_circuit.opening"), ("bench.speed", "shaft.speed_command"),
        ("bench.temperature", "fluid.temperature"),
        ("bench.friction", "compensator.friction_modulation"),
        ("bench.edges", "compensator.edge_modulation"),
        ("bench.wear", "leakage.wear_modulation"),
        ("bench.cradle", "swashplate.cradle_modulation"),
    )]
    positions = {
        "bench": (0.0, 5.0), "shaft": (0.0, 3.0), "piston_bank": (2.2, 3.0),
        "tilt": (2.2, 5.0), "swashplate": (2.2, 6.6), "stroking_piston": (4.4, 6.6),
        "rate_piston": (0.0, 6.6), "supply": (4.4, 3.0), "outlet": (4.4, 1.4),
        "leakage": (2.2, 1.2), "compensator": (6.6, 4.4), "control": (6.6, 6.6),
        "load_circuit": (6.6, 1.4), "relief": (8.8, 1.4), "case_node": (6.6, 0.0),
        "case": (4.4, -1.2), "tank": (8.8, -1.2), "reservoir": (8.8, 0.2),
        "fluid": (8.8, 6.6),
    }
    # the delivered flow is measured where the circuit leaves the outlet gallery
    sensors = {"q_out": ("load_circuit.inlet", "relief.inlet")}
    asm = Assembly("helicopter-pump", blocks, junctions, bonds, positions, sensors)
    asm.check()
    return asm
