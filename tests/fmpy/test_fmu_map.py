"""The response map through fmpy (docs/MODEL.md section 10, docs/FMU.md): smooth outputs along a
load sweep where exact solves step, directional derivatives and output derivatives equal to
central differences of the FMU's own outputs, exact solves with a warning outside the envelope,
and the map carried in a serialised state. One wheel keeps the builds short."""

import math

from conftest import LOADS_M10, Log

REALS = ["lc", "deltaMax", "deflectionMax", "Gdyn", "pApparent", "contactStiffness", "lg", "ae"]


# The current time of each instance, by id (set when it starts).
CLOCKS = {}


def loads(fn, a=10e-6, mu=0.55):
    return {"Fn": fn, "Ft": mu * fn, "a": a}


def started(model, name, mode="map", log=None, **parameters):
    slave = model.new(name, log=log, logging_on=log is not None)
    model.initialise(slave, {"nWheels": 1, "responseMode": mode, **parameters}, LOADS_M10)
    CLOCKS[id(slave)] = 0.0
    return slave


def stepped(model, slave, values):
    """Sets `values`, makes one step of 1 ms from the instance's current time, the outputs."""
    t = CLOCKS.get(id(slave), 0.0)
    model.set(slave, values)
    slave.doStep(t, 1e-3)
    CLOCKS[id(slave)] = t + 1e-3
    return model.get(slave, REALS)


def reversals(values):
    slopes = [b - a for a, b in zip(values, values[1:]) if b != a]
    return sum(1 for s, r in zip(slopes, slopes[1:]) if (s > 0) != (r > 0))


def test_map_mode_is_smooth_along_a_force_sweep_where_exact_mode_steps(model):
    sweep = [loads((2.0 + 18.0 * i / 79) * 1e3) for i in range(80)]
    lc = {}
    stiffness = {}
    for mode in ("exact", "map"):
        slave = started(model, f"sweep-{mode}", mode)
        out = [stepped(model, slave, l) for i, l in enumerate(sweep)]
        slave.terminate()
        slave.freeInstance()
        lc[mode] = [o["lc"] for o in out]
        stiffness[mode] = [o["contactStiffness"] for o in out]
    assert reversals(lc["exact"]) >= 5, lc["exact"]
    assert reversals(lc["map"]) == 0, lc["map"]
    jumps = [abs(b / a - 1) for a, b in zip(stiffness["map"], stiffness["map"][1:])]
    assert max(jumps) <= 0.05, max(jumps)
    assert all(k > 0 for k in stiffness["map"])


def test_directional_derivatives_equal_central_differences_of_the_outputs(model):
    slave = started(model, "derivatives")
    unknowns = [model.vr(n) for n in REALS]
    for base in (loads(4e3, 6e-6), loads(12e3, 18e-6, mu=0.45)):
        stepped(model, slave, base)
        for known, h in (("Fn", 5.0), ("Ft", 5.0), ("a", 1e-9)):
            got = slave.getDirectionalDerivative(unknowns, [model.vr(known)], [1.0])
            plus = stepped(model, slave, {**base, known: base[known] + h})
            minus = stepped(model, slave, {**base, known: base[known] - h})
            for name, d in zip(REALS, got):
                central = (plus[name] - minus[name]) / (2 * h)
                scale = abs(plus[name]) / abs(base[known])
                assert abs(d - central) <= 0.02 * abs(central) + 1e-9 * scale, (name, known, d, central)
            model.set(slave, base)
    slave.terminate()
    slave.freeInstance()


def test_input_derivatives_interpolate_the_step_and_give_output_derivatives(model):
    slave = started(model, "interpolation")
    rate = {"Fn": 2e5, "Ft": 1e5}  # N/(m s) over a 10 ms step: F_n' from 9.3 to 11.3 N/mm
    slave.setRealInputDerivatives([model.vr(n) for n in rate], [1, 1], list(rate.values()))
    model.set(slave, loads(9.3e3, mu=0.5))
    slave.doStep(0.0, 10e-3)
    moved = model.get(slave, REALS)
    derivatives = slave.getRealOutputDerivatives([model.vr(n) for n in REALS], [1] * len(REALS))
    # The step solved the loads at its end; the same loads set plainly give the same outputs.
    other = started(model, "plain")
    assert stepped(model, other, loads(11.3e3, mu=0.5)) == moved
    expected = other.getDirectionalDerivative([model.vr(n) for n in REALS], [model.vr("Fn"), model.vr("Ft")],
                                              [rate["Fn"], rate["Ft"]])
    for name, d, e in zip(REALS, derivatives, expected):
        assert math.isclose(d, e, rel_tol=1e-12, abs_tol=1e-300), (name, d, e)
    # Used by that step only: the next step without derivatives holds the loads.
    slave.doStep(10e-3, 10e-3)
    assert slave.getRealOutputDerivatives([model.vr("lc")], [1]) == [0.0]
    for s in (slave, other):
        s.terminate()
        s.freeInstance()


def test_loads_outside_the_envelope_are_solved_exactly_with_a_warning(model):
    log = Log()
    mapped = started(model, "outside-map", log=log)
    exact = started(model, "outside-exact", "exact")
    beyond = loads(30e3, 20e-6, mu=0.5)
    assert stepped(model, mapped, beyond) == stepped(model, exact, beyond)
    assert "left the response map's envelope" in log.text()
    inside = loads(9.3e3)
    assert stepped(model, mapped, inside) != stepped(model, exact, inside)
    assert "back inside the response map's envelope" in log.text()
    for s in (mapped, exact):
        s.terminate()
        s.freeInstance()


def test_a_serialised_state_carries_the_map(model, tmp_path):
    slave = started(model, "state", packingCache=str(tmp_path / "cache"))
    state = slave.getFMUstate()
    data = slave.serializeFMUstate(state)
    slave.freeFMUstate(state)
    reference = stepped(model, slave, loads(7e3, 8e-6))
    log = Log()
    # An instance with no cache at all: the map comes from the state, not from a build.
    other = model.new("restored", log=log, logging_on=True)
    model.initialise(other, {"nWheels": 1, "packingCache": "off"}, LOADS_M10)
    CLOCKS[id(other)] = 0.0
    restored = other.deSerializeFMUstate(data)
    other.setFMUstate(restored)
    other.freeFMUstate(restored)
    assert stepped(model, other, loads(7e3, 8e-6)) == reference
    assert "(from the restored state)" in log.text()
    for s in (slave, other):
        s.terminate()
        s.freeInstance()
