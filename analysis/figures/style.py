"""One matplotlib style for every figure, and one way to save a figure (PNG + PDF)."""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: figures are written by scripts and cluster jobs
import matplotlib.pyplot as plt  # noqa: E402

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


def save_figure(fig, path_stem):
    """Write ``path_stem.png`` (dpi 150) and ``path_stem.pdf``; return (png_path, pdf_path).

    Parent folders are created. A suffix on ``path_stem`` is replaced, not appended to.
    """
    stem = Path(path_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    png = stem.with_suffix(".png") if stem.suffix in (".png", ".pdf") else Path(f"{stem}.png")
    pdf = png.with_suffix(".pdf")
    fig.savefig(png, dpi=PNG_DPI)
    fig.savefig(pdf)
    return png, pdf
