"""rcfsim.sweep against the command line's `.step` results table, and the
interpreter released while Rust computes."""

import json
import threading
import time

import pytest

import rcfsim

BUS = "netlists/series_hybrid_bus.cir"


def test_sweep_is_the_command_lines_results_table(root, cli, tmp_path):
    results = tmp_path / "r.json"
    code, _, err = cli(
        "run", BUS, "--stop", "120", "--step-param", "np=3,5", "--step-param", "k_soc=250e3,1e6",
        "--format", "json", "--results", results, "-o", tmp_path / "w.json", "--quiet",
    )
    assert code == 0, err
    expected = json.loads(results.read_text())
    table = rcfsim.sweep_table(root / BUS, grid={"np": [3, 5], "k_soc": [250e3, 1e6]}, stop=120, jobs=2)
    assert table == expected
    rows = rcfsim.sweep(root / BUS, grid={"np": [3, 5], "k_soc": [250e3, 1e6]}, stop=120, frame=None)
    assert rows == expected["cases"]
    # Each row is the single run with those overrides (-p), to the bit.
    single = rcfsim.run(root / BUS, params={"np": 5, "k_soc": 250e3}, stop=120)
    row = next(r for r in rows if r["np"] == 5 and r["k_soc"] == 250e3)
    assert row["km_per_l"] == single.measures["km_per_l"] and row["status"] == "ok"


def test_a_deck_with_step_lines_is_the_command_lines_table(root, cli, tmp_path):
    # The flagship's 27-case study (.step lines in the deck), cut to 60 s.
    deck = "netlists/bus/study_battery_ems_generator.cir"
    results = tmp_path / "r.json"
    code, _, err = cli("run", deck, "--stop", "60", "--format", "json", "--results", results, "--quiet")
    assert code == 0, err
    expected = json.loads(results.read_text())
    assert len(expected["cases"]) >= 27
    assert rcfsim.sweep_table(root / deck, stop=60) == expected


def test_jobs_do_not_change_the_table(root):
    grid = {"np": [3, 4, 5]}
    one = rcfsim.sweep_table(root / BUS, grid=grid, stop=60, jobs=1)
    two = rcfsim.sweep_table(root / BUS, grid=grid, stop=60, jobs=2)
    assert one == two


def test_a_failed_case_is_its_row(root):
    # np = 0 strings: no battery; the case fails at its elaboration, the
    # others run, and the table says which.
    rows = rcfsim.sweep(root / BUS, grid={"np": [0, 4]}, stop=30, frame=None)
    assert [r["status"] for r in rows] == ["failed", "ok"]
    assert rows[0]["error"] and rows[1]["error"] is None


def test_frames_of_the_table(root):
    pl = pytest.importorskip("polars")
    df = rcfsim.sweep(root / BUS, grid={"np": [3, 5]}, stop=30, frame="polars")
    assert isinstance(df, pl.DataFrame) and df.height == 2
    assert df["np"].to_list() == [3.0, 5.0]


def test_nothing_to_sweep_is_bad_input(root):
    with pytest.raises(rcfsim.DeckError):
        rcfsim.sweep(root / BUS, grid={}, stop=10)
    with pytest.raises(rcfsim.DeckError):
        rcfsim.sweep(root / BUS, grid={"nosuch": [1, 2]}, stop=10)


def _wall(fn, n):
    threads = [threading.Thread(target=fn) for _ in range(n)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return time.perf_counter() - t0


def test_runs_release_the_interpreter(root):
    """Two threads run two bus cases in less than twice one case's wall
    time: the interpreter is released while Rust computes. On two cores the
    ideal ratio is 2; asserted loosely (1.3) for a shared machine, the best
    of three tries. The case runs 1 ms steps with the deck's 10 ms rows, so
    that the computation, not the rows' conversion into Python objects
    (which holds the interpreter), takes most of its time: at the deck's
    own 10 ms steps the flagship became fast enough (stop 20) for the
    conversion to bring the ratio down to 1.29."""

    def case():
        rcfsim.run(root / BUS, stop=300, tmax=1e-3)

    best = 0.0
    for _ in range(3):
        one = _wall(case, 1)
        two = _wall(case, 2)
        best = max(best, 2 * one / two)
        if best >= 1.3:
            break
    assert best >= 1.3, f"2 × one case / two threads = {best:.2f}"


def test_a_long_sweep_holds_no_waveforms(root):
    """A sweep keeps no case's waveforms: over 100 cases of the bus the
    resident memory stays within one case's waveforms (12,001 rows × 21
    columns × 8 bytes = 2.0 MB at --stop 120) of what it was after the
    first 20 (measured: 42–43.3 MB throughout, docs/performance.md); a
    leak of each case's rows would add 160 MB."""
    psutil = pytest.importorskip("psutil")
    me = psutil.Process()
    grid = {"np": [3, 4, 5, 6, 7, 8, 9, 10, 11, 12]}
    rss = []
    for k in range(10):
        rcfsim.sweep(root / BUS, grid=grid, stop=120, frame=None, params={"k_soc": 250e3 * (k + 1)})
        rss.append(me.memory_info().rss)
    one_case = 12_001 * 21 * 8
    assert max(rss[2:]) - rss[1] < one_case, [round(r / 1e6, 2) for r in rss]
