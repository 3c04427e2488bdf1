"""analysis/present/figures/diagram_figures.py: the stability diagram from summary.json "scenes"
(synthetic entries, so what each panel must show is known)."""
import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.measure import regimes
from analysis.models import theory
from analysis.present.figures import diagram_figures as dg
from analysis.present.figures.style import plt
from conftest import text_overlaps


def entry(phi, alpha, N, measured):
    return {"phi": phi, "alpha": alpha, "N": N, "regime_measured": measured,
            "regime_theory": regimes.theory_regime(N, phi, alpha),
            "k0": float(theory.k0(N, phi)), "kstar_perp": float(theory.k_perp_star(phi, alpha)),
            "kstar_H": float(theory.k_heat_star(phi, alpha))}


# α = 0.85: N = 50 homogeneous, 400 shear, 2000 clusters by the theory; 2000 measured shear
SCENES = [entry(0.4, 0.85, 50, "homogeneous"), entry(0.4, 0.85, 400, "shear"),
          entry(0.4, 0.85, 2000, "shear"), entry(0.4, 0.5, 1000, "clusters"),
          entry(0.4, 0.5, 200, None)]


def test_alpha_panel_draws_the_theory_curves_and_one_marker_set_per_regime():
    fig = dg.alpha_figure(SCENES)
    ax = fig.axes[0]
    curves = {line.get_label(): line for line in ax.get_lines()}
    perp = curves[r"$k^*_\perp$ (shear mode, theory)"]
    heat = curves[r"$k^*_H$ (heat mode, theory)"]
    alpha = perp.get_xdata()
    assert_allclose(perp.get_ydata(), theory.k_perp_star(0.4, alpha), rtol=1e-12)
    assert_allclose(heat.get_ydata(), theory.k_heat_star(0.4, alpha), rtol=1e-12)
    labels = ax.get_legend_handles_labels()[1]
    for wanted in ("measured: homogeneous", "measured: shear state", "measured: clusters",
                   "measured: not classified", "measured ≠ theory"):
        assert wanted in labels
    collections = dict(zip(labels[2:], ax.collections[3:]))  # after the 3 shaded regions
    shear = collections["measured: shear state"].get_offsets()
    assert_allclose(sorted(shear[:, 1]), sorted([SCENES[1]["k0"], SCENES[2]["k0"]]))
    # one ring: N = 2000 at α 0.85 (measured shear, theory clusters); unclassified not ringed
    rings = collections["measured ≠ theory"].get_offsets()
    assert_allclose(rings, [[0.85, SCENES[2]["k0"]]])
    assert ax.get_yscale() == "log"
    assert "α" in ax.get_xlabel() and r"\sigma^{-1}" in ax.get_ylabel()
    # 4 classified sizes, 3 agree (50 and 400 at α 0.85, 1000 at α 0.5)
    assert "3 of 4" in ax.get_title()
    plt.close(fig)


def test_right_axis_reads_k0_as_N():
    fig = dg.alpha_figure(SCENES)
    (right,) = fig.axes[0].child_axes
    assert "number of disks N" in right.get_ylabel()
    to_N, to_k = right._functions
    for N in (50, 400, 2000):
        assert_allclose(to_N(theory.k0(N, 0.4)), N, rtol=1e-12)
        assert_allclose(to_k(N), theory.k0(N, 0.4), rtol=1e-12)
    plt.close(fig)


def test_phi_figure_only_where_an_alpha_has_several_phi():
    assert dg.phi_figure(SCENES) is None
    scenes = SCENES + [entry(0.2, 0.85, 300, "shear")]
    fig = dg.phi_figure(scenes)
    ax = fig.axes[0]
    assert ax.get_title() == "α = 0.85" and "φ" in ax.get_xlabel()
    perp = [line for line in ax.get_lines() if "perp" in line.get_label()][0]
    assert_allclose(perp.get_ydata(), theory.k_perp_star(perp.get_xdata(), 0.85), rtol=1e-12)
    plt.close(fig)


def test_command_writes_png_and_pdf(tmp_path):
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps({"scenes": SCENES + [entry(0.2, 0.85, 300, "shear")]}))
    dg.main(["--summary", str(summary), "--out", str(tmp_path / "fig" / "stability_diagram")])
    for stem in ("stability_diagram", "stability_diagram_phi"):
        for ext in ("png", "pdf"):
            path = tmp_path / "fig" / f"{stem}.{ext}"
            assert path.is_file() and path.stat().st_size > 1000


def test_summary_without_scenes_is_refused(tmp_path):
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps({"runs": []}))
    with pytest.raises(SystemExit):
        dg.main(["--summary", str(summary), "--out", str(tmp_path / "x")])
    assert not (tmp_path / "x.png").exists()


def test_same_summary_gives_the_same_bytes(tmp_path):
    summary = {"scenes": SCENES}
    a = dg.write_figures(summary, tmp_path / "a")
    b = dg.write_figures(summary, tmp_path / "b")
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    assert np.all([p.suffix in (".png", ".pdf") for p in a])


def test_no_text_overlaps():
    for figure in (dg.alpha_figure(SCENES),):
        assert text_overlaps(figure) == []
        plt.close(figure)


def test_transient_clusters_are_framed_beside_the_late_state():
    # N = 2000 at α 0.85: late state shear, clusters at some τ in a seed -> framed; N = 1000 at
    # α 0.5: late clusters -> not framed (the marker says clusters); N = 400: none appeared
    scenes = [dict(e) for e in SCENES]
    scenes[2]["transient_clusters"] = {"appeared": True}
    scenes[3]["transient_clusters"] = {"appeared": True}
    scenes[1]["transient_clusters"] = {"appeared": False}
    fig = dg.alpha_figure(scenes)
    ax = fig.axes[0]
    labels = ax.get_legend_handles_labels()[1]
    frames = dict(zip(labels[2:], ax.collections[3:]))[dg.TRANSIENT_LABEL]
    assert_allclose(frames.get_offsets(), [[0.85, SCENES[2]["k0"]]])
    assert text_overlaps(fig) == []
    plt.close(fig)
    # summaries without the key draw no frame
    fig = dg.alpha_figure(SCENES)
    assert dg.TRANSIENT_LABEL not in fig.axes[0].get_legend_handles_labels()[1]
    plt.close(fig)
