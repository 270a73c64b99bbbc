"""Failures come back as exceptions with their fields, as the command line
reports them (file:line:col, the time and the component), never as a crash
of the interpreter."""

import pytest

import rcfsim


def test_bad_input_is_a_deck_error_with_its_place(root, cli):
    deck = "tests/malformed/meas_expr_unknown_param.cir"
    code, _, err = cli("run", deck, "-o", "/tmp/unused.csv")
    assert code == 2
    with pytest.raises(rcfsim.DeckError) as info:
        rcfsim.run(root / deck)
    e = info.value
    assert isinstance(e, rcfsim.RcfsimError)
    # The expectation the malformed corpus states: line 7, and the caret's
    # column in the command line's message.
    assert (e.file, e.line) == (str(root / deck), 7)
    caret = err.splitlines()[-1]
    assert e.column == caret.index("^") - caret.index("|") - 1
    assert "unknown parameter 'gian', did you mean 'gain'?" in e.message
    assert str(e) == err.strip().removeprefix("error: ").replace(deck, str(root / deck))


def test_a_deck_as_text_is_located_in_its_name():
    with pytest.raises(rcfsim.DeckError) as info:
        rcfsim.run("t\nR1 a 1k\n.tran 1m 10m\n.end\n")
    assert info.value.line == 2 and info.value.file.endswith("<text>.cir")


def test_bad_arguments_are_value_errors(root):
    with pytest.raises(ValueError):
        rcfsim.run(root / "netlists/spice/rc_ladder.cir", method="runge-kutta")
    with pytest.raises(TypeError):
        rcfsim.run(root / "netlists/spice/rc_ladder.cir", params={"r": [1, 2]})
    with pytest.raises(rcfsim.DeckError) as info:
        rcfsim.run(root / "netlists/spice/rc_ladder.cir", params={"nosuch": 1})
    assert info.value.line is None and "nosuch" in str(info.value)
    with pytest.raises(rcfsim.DeckError):
        rcfsim.run(root / "no/such/deck.cir")


def test_a_failed_simulation_is_a_simulation_error(root, cli):
    deck = "tests/regression/decks/diode_bridge_huge_filter_capacitor.cir"
    code, _, err = cli("run", deck, "-o", "/tmp/unused.csv")
    assert code == 1
    with pytest.raises(rcfsim.SimulationError) as info:
        rcfsim.run(root / deck)
    e = info.value
    assert str(e) == err.strip().removeprefix("error: ")
    # The no-progress stop of the Newton rule at about 76 µs
    # (docs/fuzzing.md, class E).
    assert 7e-5 < e.time < 8e-5
    assert e.message == str(e)


def test_a_chattering_component_is_named(root):
    # The relay thermostat with no heat capacity (tests/malformed): its
    # events cut every step, and the no-progress stop names it.
    with pytest.raises(rcfsim.SimulationError) as info:
        rcfsim.run(root / "tests/malformed/relay_thermostat_without_heat_capacity.cir")
    assert info.value.component.lower() == "arelay"
    assert info.value.time is not None and info.value.time > 0
