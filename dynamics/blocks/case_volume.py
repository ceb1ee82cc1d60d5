"""Case volume: compliance (C) collecting the internal leakage, drained to the reservoir (R).

The drain line is laminar, Q = p_case/R, so case pressure follows case drain flow, the
signal that low-cost pump monitoring reads (seed paper, section 3.2.2 (c)).
"""

from __future__ import annotations

from ..bondgraph import Block, Domain, Parameter, Port, StateVar


def block(name: str = "case") -> Block:
    return Block(
        name=name,
        kind="CaseVolume",
        content="C case volume + R drain line",
        ports=(
            Port("port", Domain.HYDRAULIC, "leakage and compensator return into the case"),
            Port("drain", Domain.HYDRAULIC, "case drain line to the reservoir"),
            Port("tap", Domain.HYDRAULIC, "case-pressure sensor tap"),
        ),
        spare_ports=("tap",),
        states=(StateVar("pressure", "Pa", 1e5, "case pressure p_case (gauge)"),),
        parameters=(
            Parameter("volume", 2.5e-4, "m^3", 1e-6, 1e-2, "oil-filled case volume (guess)"),
            Parameter("drain.resistance", 1.90476e10, "Pa s/m^3", 1e6, 1e14,
                      "calibrated: 2 bar case pressure at the rated case drain flow "
                      "(dynamics.calibration)"),
        ),
    )
