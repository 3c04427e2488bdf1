"""Tests of analysis/present/figures/theory_figures.py and analysis/present/figures/style.py."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.models import theory as th
from analysis.present.figures import theory_figures as tf
from analysis.present.figures.style import PNG_DPI, plt, save_figure
from conftest import text_overlaps

PHI, ALPHA, N = th.REFERENCE_SCENE["phi"], th.REFERENCE_SCENE["alpha"], th.REFERENCE_SCENE["N"]


def test_save_figure_writes_png_and_pdf(tmp_path):
    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [0, 1])
    png, pdf = save_figure(fig, tmp_path / "sub" / "stem")
    plt.close(fig)
    assert png.name == "stem.png" and pdf.name == "stem.pdf"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert pdf.read_bytes()[:5] == b"%PDF-"
    # dpi 150: a 2-inch-wide figure is ~300 px wide (bbox "tight" trims a little)
    width = int.from_bytes(png.read_bytes()[16:20], "big")
    assert 0.7 * 2 * PNG_DPI < width <= 2 * PNG_DPI + 10


def draw_with_the_command(out):
    """The theory figures as the pipeline's command writes them (no SOURCE_DATE_EPOCH: no PDF
    date)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.delenv("SOURCE_DATE_EPOCH", raising=False)
        tf.main(["--out", str(out), "--phi", str(PHI), "--alpha", str(ALPHA), "--N", str(N)])
    return out


@pytest.fixture(scope="module")
def cli_figures(tmp_path_factory):
    return draw_with_the_command(tmp_path_factory.mktemp("theory_figures"))


def test_cli_writes_both_figures(cli_figures):
    for stem in ("fig1_dispersion", "fig2_landau"):
        for suffix in (".png", ".pdf"):
            path = cli_figures / f"{stem}{suffix}"
            assert path.is_file() and path.stat().st_size > 1000, path


def test_dispersion_figure_content():
    fig = tf.plot_dispersion(PHI, ALPHA)
    ax = fig.axes[0]
    assert "k" in ax.get_xlabel() and "sigma" in ax.get_xlabel()
    assert "collision" in ax.get_ylabel()
    # The shear curve is the theory's z⊥, and the k0(N) markers sit at k0 of every N plotted.
    shear = next(line for line in ax.get_lines() if line.get_label() == r"$z_\perp$ (shear)")
    k, z = shear.get_data()
    assert_allclose(z, th.z_perp(k, PHI, ALPHA), rtol=1e-12)
    markers = next(line for line in ax.get_lines() if "k_0(N)" in line.get_label())
    assert_allclose(markers.get_xdata(), [th.k0(n, PHI) for n in th.STABILITY_PLOT_N])
    # Threshold lines at k*⊥ and k*_H
    vertical = [line.get_xdata()[0] for line in ax.get_lines()
                if len(line.get_xdata()) == 2 and line.get_xdata()[0] == line.get_xdata()[1]]
    for k_star in (th.k_perp_star(PHI, ALPHA), th.k_heat_star(PHI, ALPHA)):
        assert np.any(np.isclose(vertical, k_star))
    plt.close(fig)


def test_landau_figure_content():
    fig = tf.plot_landau(PHI, ALPHA, N, n_grid=61)
    contour_ax = fig.axes[0]
    assert "sigma" in contour_ax.get_xlabel() and "sigma" in contour_ax.get_ylabel()
    ring = next(line for line in contour_ax.get_lines() if "minima" in line.get_label())
    x, y = ring.get_data()
    Q_star, _ = th.landau_minimum(N, PHI, ALPHA)
    assert_allclose(np.hypot(x, y), np.sqrt(Q_star), rtol=1e-12)
    plt.close(fig)


@pytest.mark.parametrize("alpha, N_landau", [(1.0, 400), (0.5, 400), (0.85, 50)])
def test_other_parameters_draw(alpha, N_landau):
    # elastic (γ0 = 0), strongly inelastic (k*⊥ beyond 0.7) and a stable box (no ring)
    fig1 = tf.plot_dispersion(PHI, alpha)
    lo, hi = fig1.axes[0].get_ylim()
    assert lo < 0 < hi
    assert fig1.axes[0].get_xlim()[1] > th.k_perp_star(PHI, alpha)
    fig2 = tf.plot_landau(PHI, alpha, N_landau, n_grid=41)
    plt.close(fig1)
    plt.close(fig2)


def test_plot_into_given_axes():
    fig, ax = plt.subplots()
    assert tf.plot_dispersion(PHI, ALPHA, ax=ax) is fig
    plt.close(fig)


def test_cli_rejects_bad_alpha(tmp_path):
    with pytest.raises(ValueError, match="alpha"):
        tf.main(["--out", str(tmp_path), "--alpha", "1.5"])


def test_two_renders_give_identical_files(cli_figures, tmp_path):
    # no creation date in the PDFs: the same theory figures twice (the module's render and one
    # more) are the same bytes
    second = draw_with_the_command(tmp_path / "b")
    for stem in ("fig1_dispersion", "fig2_landau"):
        for suffix in (".png", ".pdf"):
            first = (cli_figures / f"{stem}{suffix}").read_bytes()
            assert first == (second / f"{stem}{suffix}").read_bytes(), stem + suffix


def test_figures_1_and_2_have_no_overlapping_text():
    # figure 1's top axis read "1000600" (two N labels 3 px apart)
    for figure in (tf.plot_dispersion(0.4, 0.85), tf.plot_landau(0.4, 0.85, 400)):
        assert text_overlaps(figure) == []
        plt.close(figure)
