"""The event-driven hard-disk reference (benchmarks/edmd_reference.py, benchmarks/edmd/edmd.cpp).

Validated against the formulas the project checks its runs with (analysis.stages.analyse, on the
reference's records): the cooling rate per collision −d ln E/dτ over Haff's (1 − α²)/2
(analyse.cooling_rate) and the collision rate over Enskog's (analyse.collision_rate), both 1 for
inelastic hard disks, over the project's early window (analysis.measure.windows.EARLY_RATES_WINDOW).
Tolerance: 3 standard errors of the mean over SEEDS seeds (their scatter; ~0.01 each here) plus
COOLING_TOLERANCE_BIAS for the cooling rate: the Maxwellian start relaxes to the homogeneous
cooling state's non-Gaussian distribution (a2 ~ 0.01 at α = 0.85, a ~0.5 % change of the rate),
and the Henderson contact value in Enskog's rate is itself ~0.5 % off at φ = 0.4.
"""

from __future__ import annotations

import numpy as np
import pytest

SEEDS = range(1, 25)
ALPHA = 0.85
BIAS = 0.01


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    from benchmarks.edmd_reference import build
    return build(), tmp_path_factory.mktemp("edmd")


def _state(folder, seed):
    from benchmarks.edmd_reference import write_initial_state
    from driver.settings import RunSettings
    return write_initial_state(RunSettings(N=400, seed=seed), folder / f"init{seed}.data")


def test_reference_cools_at_haff_rate_and_collides_at_enskog_rate(reference):
    from analysis.stages.analyse import collision_rate_ratio, cooling_rate_ratio
    from analysis.measure.windows import EARLY_RATES_WINDOW
    from benchmarks.edmd_reference import run
    exe, folder = reference
    cooling, colliding = [], []
    for seed in SEEDS:
        rows, _ = run(exe, _state(folder, seed), ALPHA, EARLY_RATES_WINDOW[1] + 1, 0.05)
        cooling.append(cooling_rate_ratio(rows, ALPHA))
        colliding.append(collision_rate_ratio(rows, 0.4))
    for name, values in (("cooling", cooling), ("collision", colliding)):
        sem = np.std(values, ddof=1) / np.sqrt(len(values))
        assert abs(np.mean(values) - 1.0) < 3 * sem + BIAS, (name, np.mean(values), sem)


def test_reference_elastic_gas_conserves_energy_and_stops_at_tau_end(reference):
    from benchmarks.edmd_reference import run
    exe, folder = reference
    rows, summary = run(exe, _state(folder, 1), 1.0, 20.0)
    # round-off of ~4000 collisions of O(1) velocities: far below 1e-12
    assert np.max(np.abs(rows["E"] - 1.0)) < 1e-12
    assert summary["tau"] == pytest.approx(20.0, abs=2.0 / 400)    # one collision is 2/N of τ
    assert summary["collisions"] == 4000


def test_reference_rescales_a_cooled_gas_without_losing_its_clock(reference):
    """At α = 0.85 the energy falls 1e4-fold by τ ~ 110: the velocities are scaled back (the
    trajectory is the same) and the real clock and energy go on smoothly through it (a record
    every 0.25 τ: E falls by < 10 % from one to the next, as before the rescale)."""
    from benchmarks.edmd_reference import run
    exe, folder = reference
    rows, summary = run(exe, _state(folder, 2), ALPHA, 150.0)
    assert summary["rescales"] >= 1
    assert rows["E"][-1] < 1e-4
    assert np.all(np.diff(rows["t"]) > 0)
    assert np.all((rows["E"][1:] / rows["E"][:-1] > 0.9) & (rows["E"][1:] / rows["E"][:-1] < 1))


def test_reference_refuses_a_missing_data_file_in_one_line(reference, tmp_path):
    from benchmarks.edmd_reference import EdmdError, run
    exe, _ = reference
    with pytest.raises(EdmdError, match=r"^.*nothere\.data: cannot be read[^\n]*$"):
        run(exe, tmp_path / "nothere.data", ALPHA, 1.0)
