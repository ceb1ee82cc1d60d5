"""The helicopter supply pump as an assembly of bonded blocks (structure by topology).

``build_pump()`` returns the :class:`~dynamics.bondgraph.Assembly`: the blocks of
the pump, the 0-junctions (common pressure nodes) and 1-junctions (common motion)
that join them, the bonds, and the flow sensors. :mod:`dynamics.assemble` writes the
compiled equations (:mod:`dynamics.model`) from it.
"""

from __future__ import annotations

import math

from .blocks import (boundary, case_volume, compensator, leakage_gaps, load_circuit,
                     outlet_line, outlet_volume, piston_bank, piston_chamber, rate_piston, relief_valve,
                     shaft, stroking_piston, swashplate)
from . import fluid
from .bondgraph import Assembly, Bond, Domain, Junction

H = Domain.HYDRAULIC
R = Domain.ROTATION


#: Piston counts a piston-fidelity pump may have.
PISTON_COUNTS = range(5, 14)


def build_pump(pistons: int | None = None) -> Assembly:
    """The default pump on the paper's test bench: pressure compensated, 9 pistons at
    mean-value fidelity; with ``pistons`` = N (5..13), at piston fidelity: one chamber
    block per piston on a rotation junction with the shaft (whose angle is then a state),
    the valve plate's kidneys resolved, the gaps per piston, and the outlet line between the
    pump's port (where the pressure is sensed) and the loading valve, which the pumping
    ripple drives (:mod:`dynamics.blocks.outlet_line`)."""
    if pistons is not None and pistons not in PISTON_COUNTS:
        raise ValueError(f"pistons = {pistons!r}: allowed {PISTON_COUNTS.start} .. {PISTON_COUNTS.stop - 1}")
    resolved = pistons is not None
    n = pistons or 0
    bank = ([piston_chamber.resolved_block(n)] + [piston_chamber.chamber(k, n) for k in range(1, n + 1)]
            if resolved else [piston_bank.block()])
    blocks = [
        fluid.block(), shaft.block(angle=resolved), *bank, swashplate.block(),
        stroking_piston.block(), rate_piston.block(), compensator.block(),
        leakage_gaps.block(resolved=resolved), case_volume.block(), outlet_volume.block(),
        load_circuit.block(own_node=resolved), relief_valve.block(), boundary.reservoir(), boundary.inlet(),
        boundary.signal_sources(pistons=n),
    ] + ([outlet_line.block()] if resolved else [])
    junctions = [
        Junction("supply", "0", H, "pump outlet node: p_out"),
        Junction("control", "0", H, "stroking-piston chamber node: p_control"),
        Junction("case_node", "0", H, "pump case node: p_case"),
        Junction("tank", "0", H, "reservoir node: 0 Pa gauge"),
        Junction("suction", "0", H, "pump inlet node: p_in, the scenario's inlet pressure"),
        Junction("tilt", "1", R, "common tilt rate of the swashplate"),
    ]
    junctions.append(Junction("barrel", "1", R, "common rotation of the shaft, the pistons and the "
                                                "films and oil that drag on them"))
    bank_bonds = [("shaft.barrel", "barrel"), ("leakage.rotation", "barrel"), ("case.rotation", "barrel")]
    circuit_node = "load" if resolved else "supply"  # at piston fidelity the outlet line's far end
    if resolved:
        junctions.append(Junction("load", "0", H, "the circuit's end of the outlet line: the loading valve"))
        bank_bonds += [("line.inlet", "supply"), ("line.outlet", "load")]
        for k in range(1, n + 1):
            bank_bonds += [(f"piston_{k}.rotation", "barrel"), (f"piston_{k}.swash", "tilt"),
                           (f"piston_{k}.outlet", "supply"), (f"piston_{k}.inlet", "suction"),
                           (f"piston_{k}.case", "case_node"), (f"bench.wear_{k}", f"piston_{k}.wear_modulation")]
    else:
        bank_bonds += [("piston_bank.rotation", "barrel"), ("piston_bank.outlet", "supply"),
                      ("piston_bank.inlet", "suction"), ("piston_bank.swash", "tilt"),
                      ("piston_bank.case", "case_node")]
    bonds = [Bond(a, b) for a, b in (
        *bank_bonds,
        ("outlet.port", "supply"),
        ("load_circuit.inlet", circuit_node), ("relief.inlet", circuit_node),
        ("compensator.pressure", "supply"), ("leakage.high", "supply"),
        ("compensator.load", "control"), ("stroking_piston.chamber", "control"),
        ("compensator.return", "case_node"), ("leakage.case", "case_node"),
        ("stroking_piston.case", "case_node"),
        ("case.port", "case_node"),
        ("leakage.low", "suction"), ("inlet.port", "suction"), ("case.drain", "tank"),
        ("load_circuit.outlet", "tank"), ("relief.outlet", "tank"), ("reservoir.port", "tank"),
        ("swashplate.tilt", "tilt"),
        ("stroking_piston.tilt", "tilt"), ("rate_piston.tilt", "tilt"),
        ("bench.opening", "load_circuit.opening"), ("bench.speed", "shaft.speed_command"),
        ("bench.temperature", "fluid.temperature"), ("bench.inlet", "inlet.pressure"),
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
        "suction": (0.8, 0.0), "inlet": (-0.6, 0.0),
        "fluid": (8.8, 6.6),
    }
    positions["barrel"] = (0.8, 1.7)  # off the ring of chambers around the bank
    if resolved:
        positions.update({"line": (5.5, 2.2), "load": (6.6, 2.6)})
        positions.update({f"piston_{k}": (2.2 + 1.2 * math.cos(2 * math.pi * k / n), 3.1 + 1.0 * math.sin(2 * math.pi * k / n))
                          for k in range(1, n + 1)})
    # the delivered flow is measured where the circuit leaves the outlet gallery
    sensors = {"q_out": ("line.inlet",) if resolved else ("load_circuit.inlet", "relief.inlet")}
    name = f"helicopter-pump-{n}-pistons" if resolved else "helicopter-pump"
    asm = Assembly(name, blocks, junctions, bonds, positions, sensors)
    asm.check()
    return asm
