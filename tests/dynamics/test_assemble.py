"""The equations are written from the bond graph: the committed model is what the
generator writes, re-bonding a port changes the equations, and graphs that cannot make
equations are refused with the place named."""

import dataclasses

import numpy as np
import pytest

from dynamics import assemble
from dynamics.bondgraph import Bond
from dynamics.calibration import rated_steady_state
from dynamics.layout import G, INPUT_SPECS, N_INPUTS, N_SIGNALS, N_STATES, P, S, U, default_parameters
from dynamics.model import evaluate
from dynamics.pump import build_pump


def test_committed_model_is_what_the_generator_writes_from_the_pump():
    assert assemble.TARGET.read_text() == assemble.model_source(), \
        "dynamics/model.py is stale: run `python -m dynamics.assemble`"


def _rebond(asm, end: str, junction: str):
    return dataclasses.replace(asm, bonds=[b for b in asm.bonds if b.source != end] + [Bond(end, junction)])


def _inputs() -> np.ndarray:
    u = np.zeros(N_INPUTS)
    for name, (_, _, _, default, _) in INPUT_SPECS.items():
        u[getattr(U, name.replace(".", "_"))] = default
    return u


def _rhs(func, y, p, u):
    dy, sig = np.empty(N_STATES), np.empty(N_SIGNALS)
    func(y, p, u, dy, sig)
    return dy, sig


def test_rebonding_the_return_port_to_the_tank_changes_the_equations(tmp_path):
    """Today's pump vents the compensator's return port into the case. Bonded to the tank
    instead, the return-edge flow leaves the case balance (by exactly that flow over the
    case capacitance) and the spool's spring chamber sees the reservoir, not the case."""
    asm = build_pump()
    moved = _rebond(asm, "compensator.return", "tank")
    source = assemble.model_source(moved)
    assert "e_return=e_tank" in source and "e_return=e_case_node" in assemble.model_source(asm)
    new = assemble.load_model(moved, tmp_path).evaluate.py_func  # the laws stay compiled

    p = default_parameters()
    y = rated_steady_state(p)
    y[S.compensator_spool_position] = -40e-6  # stroking side: the return edge is open
    u = _inputs()
    dy_old, sig_old = _rhs(evaluate, y, p, u)
    dy_new, sig_new = _rhs(new, y, p, u)
    q_return = sig_old[G.q_return]
    assert q_return > 1e-6  # m^3/s: a real flow to move
    # the case loses exactly the return flow: d(p_case)/dt * C_case changes by q_return
    from dynamics.fluid import effective_bulk_modulus
    k_case = effective_bulk_modulus(y[S.case_pressure], p[P.fluid_bulk_modulus], p[P.fluid_air_fraction],
                                    p[P.fluid_polytropic_index], p[P.fluid_atmospheric_pressure],
                                    p[P.fluid_vapour_pressure])
    c_case = p[P.case_volume] / k_case
    assert (dy_old[S.case_pressure] - dy_new[S.case_pressure]) * c_case == pytest.approx(q_return, rel=1e-9)
    # the spool's force balance now uses p_out - 0 instead of p_out - p_case (plus the
    # return edge's flow force, which grows with its drop: 1.4 % of the change here)
    a_s = p[P.compensator_sensing_area]
    dv = (dy_new[S.compensator_spool_velocity] - dy_old[S.compensator_spool_velocity]) * p[P.compensator_spool_mass]
    assert dv == pytest.approx(a_s * y[S.case_pressure], rel=0.03)
    # a larger drop across the return edge drains the control chamber faster
    assert sig_new[G.q_return] > q_return
    assert dy_new[S.stroking_piston_pressure] < dy_old[S.stroking_piston_pressure]
    # what the bonds do not touch is unchanged, bit for bit
    for state in (S.outlet_pressure, S.swashplate_rate, S.relief_velocity):
        assert dy_new[state] == dy_old[state]


def test_the_inlet_reads_the_junction_it_is_bonded_to(tmp_path):
    """The suction kidney's pressure is the tank junction's effort, not a constant: bonded
    to the case instead, the pistons draw from the case."""
    moved = _rebond(build_pump(), "piston_bank.inlet", "case_node")
    source = assemble.model_source(moved)
    assert "e_inlet=e_case_node" in source
    new = assemble.load_model(moved, tmp_path).evaluate.py_func
    p = default_parameters()
    y = rated_steady_state(p)
    u = _inputs()
    dy_old, sig_old = _rhs(evaluate, y, p, u)
    dy_new, _ = _rhs(new, y, p, u)
    # the case now supplies the geometric flow (less pre-compression): its pressure falls fast
    assert dy_new[S.case_pressure] < dy_old[S.case_pressure] - 1e6
    assert dy_new[S.outlet_pressure] != dy_old[S.outlet_pressure]


def test_graphs_that_cannot_make_equations_are_refused_with_the_place_named():
    asm = build_pump()
    two_stores = _rebond(asm, "case.port", "supply")
    with pytest.raises(assemble.AssemblyError, match=r"junction supply .*2 elements set its pressure"):
        assemble.model_source(two_stores)
    no_store = dataclasses.replace(asm, bonds=[b for b in asm.bonds if b.source != "outlet.port"],
                                   blocks=asm.blocks)
    outlet = dataclasses.replace(asm.block("outlet"), spare_ports=("port", "tap"))
    no_store = dataclasses.replace(no_store, blocks=[outlet if b.name == "outlet" else b for b in asm.blocks])
    with pytest.raises(assemble.AssemblyError, match=r"junction supply .*0 elements set its pressure"):
        assemble.model_source(no_store)
    hydraulic_direct = dataclasses.replace(
        asm, bonds=[b for b in asm.bonds if b.source not in ("relief.inlet",)] + [Bond("relief.inlet", "outlet.tap")])
    outlet_tap = dataclasses.replace(asm.block("outlet"), spare_ports=())
    hydraulic_direct = dataclasses.replace(
        hydraulic_direct, blocks=[outlet_tap if b.name == "outlet" else b for b in asm.blocks])
    with pytest.raises(assemble.AssemblyError, match="hydraulic ports join through a 0-junction"):
        assemble.model_source(hydraulic_direct)


def test_every_law_argument_resolves_and_misspelt_ones_are_named():
    """A law whose argument names nothing in the graph is refused naming block, kernel
    and argument (here: a kernel reading a parameter the block does not have)."""
    from dynamics.bondgraph import Law
    from dynamics.blocks import rate_piston

    asm = build_pump()
    bad = dataclasses.replace(asm.block("rate_piston"),
                              laws=(Law(rate_piston.moment, ("e_tilt",)),))
    broken = dataclasses.replace(asm, blocks=[bad if b.name == "rate_piston" else b for b in asm.blocks])
    with pytest.raises(assemble.AssemblyError, match=r"rate_piston\.moment: no parameter 'rate_piston_beta'"):
        assemble.model_source(broken)


def _with_block(asm, block):
    return dataclasses.replace(asm, blocks=[block if b.name == block.name else b for b in asm.blocks])


def test_law_outputs_outside_the_contract_are_refused_with_the_law_named():
    """A misspelt output would drop out of its junction's balance, a doubled one would
    overwrite the other: both are refused, as are outputs on the wrong kind of port."""
    from dynamics.bondgraph import Law

    asm = build_pump()
    rate = asm.block("rate_piston")
    law = rate.laws[0]
    misspelt = _with_block(asm, dataclasses.replace(rate, laws=(Law(law.kernel, ("e_tlt",)),)))
    with pytest.raises(assemble.AssemblyError, match=r"rate_piston\.laws: output 'e_tlt' names no port"):
        assemble.model_source(misspelt)
    doubled = _with_block(asm, dataclasses.replace(rate, laws=(law, law)))
    with pytest.raises(assemble.AssemblyError, match=r"output 'e_tilt' is given by two laws of rate_piston"):
        assemble.model_source(doubled)
    flow_on_shaft = _with_block(asm, dataclasses.replace(rate, laws=(Law(law.kernel, ("q_tilt",)),)))
    with pytest.raises(assemble.AssemblyError, match=r"'q_tilt' does not apply to a rotation port"):
        assemble.model_source(flow_on_shaft)
    no_state = _with_block(asm, dataclasses.replace(rate, laws=(Law(law.kernel, ("d_angle",)),)))
    with pytest.raises(assemble.AssemblyError, match=r"'d_angle' is the derivative of no state of rate_piston"):
        assemble.model_source(no_state)
    unknown = _with_block(asm, dataclasses.replace(rate, laws=(Law(law.kernel, ("tilt_moment",)),)))
    with pytest.raises(assemble.AssemblyError, match=r"'tilt_moment' is not a q_, c_, e_, i_, f_, d_ or g_ name"):
        assemble.model_source(unknown)


def test_a_displacement_read_where_none_is_integrated_is_refused():
    """At mean-value fidelity the shaft's rotation junction integrates no angle."""
    from dynamics.bondgraph import Law

    def probe(x_rotation):
        return x_rotation

    asm = build_pump()
    bank = asm.block("piston_bank")
    probed = _with_block(asm, dataclasses.replace(bank, laws=bank.laws + (Law(probe, ("g_spool_friction",)),)))
    with pytest.raises(assemble.AssemblyError, match=r"piston_bank\.probe: 'x_rotation': no port on junction "
                                                     r".* declares a displacement"):
        assemble.model_source(probed)


def test_flow_sensors_are_checked_against_the_graph():
    asm = build_pump()
    for ports, message in ((("shaft.barrel",), "shaft.barrel is not a hydraulic port"),
                           (("relief.inlet", "relief.inlet"), "a port is listed twice"),
                           (("relief.nozzle",), "relief has no port 'nozzle'"),
                           (("reservoir.port",), r"reservoir\.port neither passes nor stores oil")):
        bad = dataclasses.replace(asm, flow_sensors={"q_out": ports})
        with pytest.raises(assemble.AssemblyError, match=rf"flow sensor 'q_out': {message}"):
            assemble.model_source(bad)


def test_the_input_laws_run_apart_and_follow_their_channel():
    """The oil's properties are the written model's one input law, on the temperature
    channel: evaluate is evaluate_given on input_values' values, and while the temperature
    ramps the integrator refreshes them at every stage and output (the viscosity signal is
    the property law's at each output's temperature), while a held temperature leaves them
    as computed at t = 0."""
    from dynamics import fluid, model
    from dynamics.signals import constant, ramp
    from dynamics.simulator import Case, simulate

    assert model.INPUT_LAW_CHANNELS == (U.fluid_temperature,) and model.N_INPUT_VALUES == 5
    p = default_parameters()
    u = np.array([s(0.0) for s in Case(duration=1.0).channel_signals()])
    y = np.ones(N_STATES)
    w = np.empty(model.N_INPUT_VALUES)
    model.input_values(p, u, w)
    dy1, dy2, sig1, sig2 = np.empty(N_STATES), np.empty(N_STATES), np.empty(N_SIGNALS), np.empty(N_SIGNALS)
    evaluate(y, p, u, dy1, sig1)
    model.evaluate_given(y, p, u, w, dy2, sig2)
    assert np.array_equal(dy1, dy2) and np.array_equal(sig1, sig2, equal_nan=True)

    def law(temperature):
        return fluid.properties(temperature, p[P.fluid_density], p[P.fluid_expansion], p[P.fluid_walther_40],
                                p[P.fluid_walther_slope])[1]

    warming = simulate(Case(duration=0.2, output_rate=500.0, inputs={"fluid.temperature": ramp(0.0, 0.2, 20.0, 80.0)}))
    assert warming.ok
    expected = [law(temperature) for temperature in warming["oil_temperature"]]
    assert np.array_equal(warming["viscosity"], expected)
    assert warming["viscosity"][0] > 3 * warming["viscosity"][-1]
    held = simulate(Case(duration=0.2, output_rate=500.0, inputs={"fluid.temperature": constant(20.0)}))
    assert np.all(held["viscosity"] == law(20.0))
