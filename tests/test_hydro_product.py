"""analysis/stages/hydro_product.py: the 1D hydrodynamics solved once per (φ, α, N) and kept, so the
sweep and the run figures read it instead of solving again."""
import json
import math

import numpy as np
import pytest

from analysis.stages import hydro_product
from analysis.models import hydrodynamics as hd

# a small scene with a short late window (tau_fit_min 2): a solve in about a second
N, PHI, ALPHA, TAU_END, FIT_MIN = 30, 0.4, 0.85, 6.0, 2.0


@pytest.fixture(scope="module")
def product(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hydro") / "N30"
    hydro_product.write_product(N, PHI, ALPHA, TAU_END, folder, tau_fit_min=FIT_MIN)
    return folder


def test_the_product_holds_what_solve_returns_for_each_closure(product):
    stored = hydro_product.read_product(product)
    assert (stored["N"], stored["phi"], stored["alpha"], stored["tau_end"]) == (
        N, PHI, ALPHA, TAU_END)
    for closure in hd.CLOSURES:
        solved = hd.solve(N, PHI, ALPHA, TAU_END, tau_fit_min=FIT_MIN, closure=closure)
        # exact: the same deterministic solve, floats through JSON unchanged (NaN as null)
        assert stored["closures"][closure] == {
            k: None if isinstance(v, float) and math.isnan(v) else v for k, v in solved.items()}


def test_a_stored_solution_loads_as_the_solved_history(product):
    for closure in hd.CLOSURES:
        scene = hd.Scene(N=N, phi=PHI, alpha=ALPHA, closure=closure)
        solved = hd.ShearHydrodynamics(scene).run(TAU_END)
        loaded = hydro_product.load_history(hydro_product.history_file(product, closure), N,
                                            PHI, ALPHA, closure)
        for key in hydro_product.RECORDS:
            np.testing.assert_array_equal(getattr(loaded, key), getattr(solved, key))
        assert loaded.steps == solved.steps
        for a, b in zip(hd.phase_profiles(loaded), hd.phase_profiles(solved)):
            np.testing.assert_array_equal(a, b)


def test_a_closure_that_cannot_solve_is_noted_not_raised(tmp_path):
    # tau_end within the late window's start: solve() refuses it; the product says why
    hydro_product.write_product(N, PHI, ALPHA, 3.0, tmp_path, tau_fit_min=FIT_MIN)
    closures = json.loads((tmp_path / hydro_product.HYDRO_JSON).read_text())["closures"]
    for closure in hd.CLOSURES:
        assert "fewer than 3 records" in closures[closure]["error"]
        assert not hydro_product.history_file(tmp_path, closure).exists()


def test_the_command_line_refuses_a_bad_setting_in_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        hydro_product.main(["--N", "1", "--phi", "0.4", "--alpha", "0.85", "--tau-end", "600",
                            "--out", str(tmp_path / "x")])
    assert stop.value.code == 2
    assert "N must be an integer >= 2, got 1" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
