"""One matplotlib style for every figure, one colour sequence, and one way to save a figure
(PNG + PDF, byte-identical when drawn twice from the same data)."""
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: figures are written by scripts and cluster jobs
import matplotlib.pyplot as plt  # noqa: E402

from analysis.models.hydrodynamics import NAVIER_STOKES, RHEOLOGY  # noqa: E402

PNG_DPI = 150

STYLE = {
    "figure.figsize": (6.0, 4.2),
    "figure.dpi": 100,
    "font.size": 10,
    "axes.labelsize": 11,
    "axes.titlesize": 11,
    "legend.fontsize": 9,
    "legend.frameon": False,
    "lines.linewidth": 1.6,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "savefig.bbox": "tight",
    "pdf.fonttype": 42,  # embed TrueType so PDF text stays editable/searchable
}

plt.rcParams.update(STYLE)


def apply_style():
    """Re-apply the project style (e.g. after a caller changed rcParams)."""
    plt.rcParams.update(STYLE)


# A perceptual map without its light end (viridis' yellow N = 400 line was near invisible on
# white): plasma from dark blue to pink, every colour at contrast >= 3 against white.
SEQUENCE_MAP = "plasma"
SEQUENCE_RANGE = (0.0, 0.62)


# The 1D hydrodynamics' two stress closures (analysis/models/hydrodynamics.py CLOSURES): one legend
# name and one line pattern each in every figure that draws them (figs 4-7); the colour is each
# figure's own (a colour free in that figure).
HYDRO_NAMES = {NAVIER_STOKES: "1D hydrodynamics, Navier–Stokes",
               RHEOLOGY: "1D hydrodynamics, shear-flow rheology"}
HYDRO_LINESTYLES = {NAVIER_STOKES: "-.", RHEOLOGY: (0, (1.0, 1.0))}   # dash-dot, dense dots


def sequence_colours(n: int) -> list:
    """n colours of an ordered sequence (e.g. one per N), dark blue to pink, all readable
    on white."""
    low, high = SEQUENCE_RANGE
    cmap = plt.get_cmap(SEQUENCE_MAP)
    if n <= 1:
        return [cmap(low)]
    return [cmap(low + (high - low) * i / (n - 1)) for i in range(n)]


def plain_log_ticks(axis, values) -> None:
    """Ticks at ``values`` on a log axis, labelled as plain numbers (200, not 2×10²)."""
    from matplotlib.ticker import FixedLocator, NullLocator, ScalarFormatter

    axis.set_major_locator(FixedLocator(sorted(set(float(v) for v in values))))
    formatter = ScalarFormatter()
    formatter.set_scientific(False)
    axis.set_major_formatter(formatter)
    axis.set_minor_locator(NullLocator())


def panel_note(ax, text: str, corner: str = "upper right") -> None:
    """A short note inside a panel, e.g. that the panel is noise-dominated."""
    top = corner.startswith("upper")
    ax.text(0.98, 0.97 if top else 0.03, text, transform=ax.transAxes, ha="right",
            va="top" if top else "bottom", fontsize=8,
            color="0.25", bbox={"boxstyle": "round", "facecolor": "white", "edgecolor": "0.7",
                                "alpha": 0.9})


def legend_outside(ax, **kwargs) -> None:
    """The legend to the right of the panel, off the data (saved with bbox "tight")."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, **kwargs)


def name_the_run(fig, N, seed) -> None:
    """Put "N = …, seed …" on the first line of a per-run figure's title."""
    ax = fig.axes[0]
    for loc in ("center", "left", "right"):
        title = ax.get_title(loc)
        if title:
            ax.set_title(f"N = {N}, seed {seed}\n{title}", loc=loc)
            return
    ax.set_title(f"N = {N}, seed {seed}")


def pdf_metadata() -> dict:
    """PDF metadata that makes two renders of one figure identical: matplotlib stamps the
    current time as CreationDate unless SOURCE_DATE_EPOCH is set (then it uses that time);
    without it, the date is left out."""
    return {} if os.environ.get("SOURCE_DATE_EPOCH") else {"CreationDate": None}


def save_figure(fig, path_stem):
    """Write ``path_stem.png`` (dpi 150) and ``path_stem.pdf``; return (png_path, pdf_path).

    Parent folders are created. A suffix on ``path_stem`` is replaced, not appended to. The
    files hold no time stamp (see pdf_metadata; matplotlib's PNG has none), so the same figure
    gives the same bytes.
    """
    stem = Path(path_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    png = stem.with_suffix(".png") if stem.suffix in (".png", ".pdf") else Path(f"{stem}.png")
    pdf = png.with_suffix(".pdf")
    fig.savefig(png, dpi=PNG_DPI)
    fig.savefig(pdf, metadata=pdf_metadata())
    return png, pdf
