"""The assembly as data: blocks, ports, bonds, dotted parameter names."""

import dataclasses

import pytest

from dynamics.bondgraph import Bond
from dynamics.layout import MODULATED, PARAMETER_NAMES, PUMP, parameter_vector
from dynamics.pump import build_pump

EXPECTED_BLOCKS = {"shaft", "piston_bank", "swashplate", "stroking_piston", "rate_piston",
                   "compensator", "leakage", "case", "outlet", "load_circuit", "relief", "fluid"}


def test_every_block_of_the_design_is_there_and_every_port_is_bonded_or_spare():
    asm = build_pump()
    assert EXPECTED_BLOCKS <= {b.name for b in asm.blocks}
    asm.check()  # raises on any unbonded, doubly bonded or mismatched port


def test_check_names_an_unbonded_port():
    asm = build_pump()
    broken = dataclasses.replace(asm, bonds=[b for b in asm.bonds if b.source != "relief.inlet"])
    with pytest.raises(ValueError, match=r"relief\.inlet is neither bonded nor declared spare"):
        broken.check()


def test_check_rejects_a_bond_across_domains():
    asm = build_pump()
    bonds = [b for b in asm.bonds if b.source != "shaft.barrel"] + [Bond("shaft.barrel", "supply")]
    with pytest.raises(ValueError, match="joins rotation to hydraulic"):
        dataclasses.replace(asm, bonds=bonds).check()


def test_dotted_names_are_unique_and_reach_the_fault_parameters():
    assert len(set(PARAMETER_NAMES)) == len(PARAMETER_NAMES)
    for name in ("compensator.friction.breakaway", "compensator.edge_supply.radius",
                 "compensator.edge_feed.radius", "compensator.edge_return.radius",
                 "leakage.slipper.film", "leakage.piston.clearance", "swashplate.cradle.coulomb"):
        assert name in MODULATED
    assert "piston_bank.count" in PARAMETER_NAMES


def test_parameter_overrides_are_range_checked():
    with pytest.raises(ValueError, match=r"'leakage\.slipper\.film' = 0\.5 is out of range: allowed 1e-06 \.\. 0\.0001 m"):
        parameter_vector({"leakage.slipper.film": 0.5})
    with pytest.raises(ValueError, match="unknown parameter 'compensator.nope'"):
        parameter_vector({"compensator.nope": 1.0})
    with pytest.raises(ValueError, match="whole number"):
        parameter_vector({"piston_bank.count": 8.5})


def test_describe_lists_blocks_ports_and_bonds():
    text = PUMP.describe()
    for name in EXPECTED_BLOCKS:
        assert f"[{name}]" in text
    assert "compensator.pressure" in text and "supply" in text


def test_derived_parameters_follow_their_sources():
    """Each block's derived parameters sit after the parameters, computed from them: the
    defaults' slots hold the kernels' values, an override of a source moves its derived
    slots, and a derived parameter of a modulable one is refused (it would go stale)."""
    import math

    from dynamics.bondgraph import Derived
    from dynamics.laws.angles import cosine
    from dynamics.layout import MEAN_VALUE, Layout

    P = MEAN_VALUE.P
    names = MEAN_VALUE.derived_names
    assert {"swashplate.tan_max_angle", "compensator.jet_cosine", "relief.cone_sine", "relief.cone_cosine",
            "piston_bank.full_stroke_sines", "leakage.valve_plate.lands", "fluid.walther_slope"} <= set(names)
    assert MEAN_VALUE.n_parameters == len(PARAMETER_NAMES) + len(names)
    default = parameter_vector()
    assert default[P.swashplate_tan_max_angle] == math.tan(default[P.swashplate_max_angle])
    assert default[P.leakage_slipper_log_ratio] == pytest.approx(math.log(2.0), rel=1e-15)
    steep = parameter_vector({"swashplate.max_angle": 0.3, "relief.cone_angle": 0.5})
    assert steep[P.swashplate_tan_max_angle] == math.tan(0.3)
    assert (steep[P.relief_cone_sine], steep[P.relief_cone_cosine]) == (math.sin(0.5), math.cos(0.5))
    assert steep[P.compensator_jet_cosine] == default[P.compensator_jet_cosine]

    asm = build_pump()
    leak = asm.block("leakage")
    asm.blocks[asm.blocks.index(leak)] = dataclasses.replace(
        leak, derived=leak.derived + (Derived("film_cosine", "1", cosine, ("slipper.film",), "nonsense"),))
    with pytest.raises(ValueError, match=r"leakage\.film_cosine.*'leakage\.slipper\.film' is modulable"):
        Layout(asm)
