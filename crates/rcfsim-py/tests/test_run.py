"""rcfsim.run against the command line: the same deck, the same numbers,
bit for bit (the CSV's shortest round-trip digits read back as the same
doubles), the same measures and meta; decks as text; overrides."""

import csv
import json
import math

import numpy as np
import pytest

import rcfsim

DECKS = ["netlists/series_hybrid_bus.cir", "netlists/spice/rc_ladder.cir", "netlists/spice/diode_bridge.cir"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, np.array([[float(x) for x in r] for r in body]).T


@pytest.mark.parametrize("deck", DECKS)
def test_run_is_the_command_lines_csv_bit_for_bit(deck, root, cli, tmp_path):
    out = tmp_path / "out.csv"
    code, _, err = cli("run", deck, "-o", out, "--quiet")
    assert code == 0, err
    header, columns = read_csv(out)
    r = rcfsim.run(root / deck)
    assert r.columns == header
    for name, col in zip(header, columns):
        got = r[name]
        assert got.dtype == np.float64 and got.shape == col.shape
        # Bit for bit: the same doubles, compared as integers.
        assert np.array_equal(got.view(np.uint64), col.view(np.uint64)), name
    assert np.array_equal(r.time, columns[0])


def test_measures_and_meta_are_the_json_meta(root, cli):
    deck = "netlists/series_hybrid_bus.cir"
    code, out, err = cli("run", deck, "--format", "json", "--quiet")
    assert code == 0, err
    meta = json.loads(out)["meta"]
    r = rcfsim.run(root / deck)
    assert r.measures == meta["measures"]
    for key in ["accepted_steps", "rejected_steps", "newton_iterations", "factorizations", "method", "warnings"]:
        assert r.meta[key] == meta[key], key
    # The call's wall time, Python's only (the command line's JSON stays
    # reproducible): positive, and under a minute for a 0.5 s run.
    assert "wall_time_s" not in meta and 0 < r.meta["wall_time_s"] < 60
    # km/L from the measures against the distance and fuel columns' ends
    # (both cumulative): the measure is MAX, the bus rolls back 2.7 mm at
    # stops, so 1e-6 relative.
    km_per_l = r["veh.distance"].max() / 1000 / r["eng.fuel"].max()
    assert math.isclose(r.measures["km_per_l"], km_per_l, rel_tol=1e-12)


def test_overrides_are_the_command_lines(root, cli, tmp_path):
    deck = "netlists/series_hybrid_bus.cir"
    out = tmp_path / "p.csv"
    code, _, err = cli("run", deck, "-p", "np=6", "-p", "k_soc=2*250e3", "--stop", "60", "-o", out, "--quiet")
    assert code == 0, err
    header, columns = read_csv(out)
    r = rcfsim.run(root / deck, params={"np": 6, "k_soc": "2*250e3"}, stop=60)
    assert r.columns == header
    assert all(np.array_equal(r[n], c) for n, c in zip(header, columns))
    base = rcfsim.run(root / deck, stop=60)
    assert not np.array_equal(base["bat.soc"], r["bat.soc"])


def test_a_deck_as_text_resolves_its_files_from_base_dir(root):
    text = (root / "netlists/series_hybrid_bus.cir").read_text()
    a = rcfsim.run(text, base_dir=root / "netlists", stop=30)
    b = rcfsim.run(root / "netlists/series_hybrid_bus.cir", stop=30)
    assert a.columns == b.columns
    assert all(np.array_equal(a[n], b[n]) for n in a.columns)
    rc = "rc\nV1 in 0 DC 1\nR1 in out 1k\nC1 out 0 1u\n.ic v(out)=0\n.tran 10u 5m uic\n.print tran v(out)\n.end\n"
    r = rcfsim.run(rc)
    # The RC charge against 1 - exp(-t/τ): trapezoidal steps of τ/100, so
    # the error is (h/τ)²/12 ≈ 1e-5 of the swing.
    assert np.max(np.abs(r["v(out)"] - (1 - np.exp(-r.time / 1e-3)))) < 2e-5


def test_frames(root):
    r = rcfsim.run(root / "netlists/spice/rc_ladder.cir")
    pl = pytest.importorskip("polars")
    df = r.to_polars()
    assert df.columns == r.columns and df.height == len(r)
    assert np.array_equal(df["time"].to_numpy(), r.time)
    pd = pytest.importorskip("pandas")
    pdf = r.to_pandas()
    assert list(pdf.columns) == r.columns and len(pdf) == len(r)


def test_energy_ledger_is_the_command_lines(root, cli):
    deck = "netlists/series_hybrid_bus.cir"
    code, out, err = cli("run", deck, "--format", "json", "--energy", "--quiet", "--stop", "60")
    assert code == 0, err
    e = rcfsim.run(root / deck, energy=True, stop=60).energy
    assert e == json.loads(out)["meta"]["energy"]
    # Its closure, recomputed: supplied − dissipated − Δstored, relative to
    # what was supplied; the bus's Gear-2 steps of 10 ms close it to 1e-4.
    closure = (e["supplied_j"] - e["dissipated_j"] - (e["stored_j"] - e["stored_start_j"])) / e["supplied_j"]
    assert math.isclose(closure, e["closure_error"], rel_tol=1e-6, abs_tol=1e-12)
    assert abs(closure) < 1e-4
    assert rcfsim.run(root / deck, stop=1).energy is None


def test_components_are_the_catalogue(cli):
    code, out, _ = cli("components")
    assert code == 0
    listed = {line.split()[0] for line in out.splitlines() if line and not line.startswith("#")}
    data = rcfsim.components()
    assert {c["type"] for c in data} == listed
    r = next(c for c in data if c["type"] == "resistor")
    assert r["letter"] == "R" and any(p["name"] == "r" for p in r["parameters"])


def test_check_is_the_command_lines(root, cli):
    code, out, _ = cli("check", "netlists/spice/rc_ladder.cir")
    assert code == 0
    assert rcfsim.check(root / "netlists/spice/rc_ladder.cir").splitlines()[1:] == out.splitlines()[1:]


def test_warnings_are_the_command_lines(root, cli):
    deck = "netlists/series_hybrid_bus.cir"
    code, _, err = cli("run", deck, "-o", "/tmp/unused.csv")
    assert code == 0
    expected = [line.split(f"warning: {deck}: ", 1)[1] for line in err.splitlines() if line.startswith("warning:")]
    with pytest.warns(rcfsim.RcfsimWarning) as record:
        r = rcfsim.run(root / deck)
    assert [str(w.message) for w in record] == expected == r.warnings
