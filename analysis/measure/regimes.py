"""Regimes of the freely cooling gas: what the theory predicts for a box, what a run shows, and
which box sizes to simulate to see the theory's window from both sides.

Theory (``theory_regime``), from k0 = 2π/L against the thresholds k*⊥(φ, α), k*_H(φ, α) of
analysis/models/theory.py:
    k0 ≥ k*⊥          "homogeneous"  every mode of the box is stable
    k*_H < k0 < k*⊥   "shear"        the shear mode at k0 grows, the heat mode is stable
    k0 ≤ k*_H         "clusters"     the heat mode at k0 grows: density clusters

Measured (``classify``), from one frame or late-time means (``classify_run``: the means over
the dumps with τ ≥ ½ τ_last; ``regime_history``: every dump alone, since near a threshold
clusters can form and dissolve again before the late dumps), in this order:
    1. "clusters" when the cluster fraction (analysis/measure/structure.py: disks in coarse cells more
       than 3 Poisson sd above the mean count) exceeds the homogeneous gas's expectation by
       more than 3 of its sd: f > E_hom[f] + 3 sd_hom[f], both for Poisson cells, which bound a
       homogeneous hard-disk gas's (S(k) < 1) from above. Clusters take precedence: a
       clustering gas also carries shear flows.
    2. "shear" when the shear-mode amplitude A/v̄0 (shear_fits.fit_shear_state, the quantity
       analysis.json calls shear_amplitude_over_v0) exceeds its thermal-noise level:
       A/v̄0 > SHEAR_NOISE_FACTOR / √N. For a homogeneous Maxwell gas the fit's two
       coefficients of cos k0s, sin k0s each have sd (2T/N)^½, i.e. (1/N)^½ in units of
       v̄0 = (2T)^½, so A/v̄0 of one state is Rayleigh with σ = N^−½; the fit keeps the larger
       of the two states, and P(max > c σ) ≈ 2 e^{−c²/2}. c = 3.82 puts that false-positive
       probability at 0.135%, the one-sided 3σ Gaussian tail. (A mean over late dumps has a
       smaller noise spread, so the one-frame thresholds are conservative for it.)
    3. otherwise "homogeneous".

Sizes (``auto_sizes``): a few N inside the window N_shear < N < N_heat (theory.size_window),
some with k0 above k*⊥ (N < N_shear) and some below k*_H (N > N_heat) as far as N_min, N_max
allow, each at least a factor K_MARGIN in k0 (K_MARGIN² in N) from a threshold: near one the
growth or decay rate D(k0² − k*²) → 0, so a run of finite τ cannot decide its state, and the
thresholds themselves carry the transport coefficients' uncertainty (D⊥: 0.334 vs 0.340, 1%
in k*⊥; k*_H from the elastic Enskog κ with μ = 0).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from analysis.io import reading
from analysis.fitting import shear_fits
from analysis.measure import structure
from analysis.models import theory

REGIMES = ("homogeneous", "shear", "clusters")
SHEAR_FALSE_POSITIVE = 0.00135            # one-sided 3σ Gaussian tail
SHEAR_NOISE_FACTOR = math.sqrt(2.0 * math.log(2.0 / SHEAR_FALSE_POSITIVE))   # 3.82
CLUSTER_SIGMAS = 3.0
K_MARGIN = 1.15
N_MIN_DEFAULT = 20          # the smallest box worth running (the driver accepts N >= 2)
N_MAX_DEFAULT = 4000        # "a few thousand" (issue 16); set it from the cost budget
LATE_FROM = 0.5             # a run's late dumps: τ >= LATE_FROM · τ_last


# ---------------------------------------------------------------------- theory

def theory_regime(N, phi, alpha, D=None):
    """The linear theory's regime of an N-disk box (module docstring); k0 on a threshold counts
    as the stable side of it."""
    k0 = float(theory.k0(N, phi))
    if k0 >= float(theory.k_perp_star(phi, alpha, D)):
        return "homogeneous"
    if k0 > float(theory.k_heat_star(phi, alpha)):
        return "shear"
    return "clusters"


@dataclass(frozen=True)
class SizeChoice:
    """Box sizes per interval of the theory's window, and the window (non-integer N)."""
    phi: float
    alpha: float
    window: theory.SizeWindow
    above: tuple       # k0 > k*⊥ (homogeneous)
    inside: tuple      # k*_H < k0 < k*⊥ (shear)
    below: tuple       # k0 < k*_H (clusters)
    notes: tuple       # which requested sizes did not fit, and why

    @property
    def sizes(self) -> list:
        return sorted(self.above + self.inside + self.below)


def _count(name, value, minimum):
    if int(value) != value or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _integers_in(lo, hi, n, single):
    """n integers spread geometrically over [lo, hi] (fewer if they collide); for n = 1 the
    end or the centre named by single ("lo", "hi", "centre")."""
    if n == 0 or math.ceil(lo) > math.floor(hi):
        return ()
    if n == 1:
        value = {"lo": lo, "hi": hi, "centre": math.sqrt(lo * hi)}[single]
        values = np.array([value])
    else:
        values = np.geomspace(lo, hi, n)
    values = np.clip(np.rint(values), math.ceil(lo), math.floor(hi)).astype(int)
    return tuple(sorted(set(values.tolist())))


def auto_sizes(phi, alpha, n_inside=3, n_above=1, n_below=1, N_min=N_MIN_DEFAULT,
               N_max=N_MAX_DEFAULT, k_margin=K_MARGIN, D=None) -> SizeChoice:
    """Sizes to map the theory's window at (φ, α) (module docstring).

    inside: n_inside sizes geometrically over [N_shear m², N_heat / m²] (m = k_margin; one
            size: the interval's geometric centre);
    above:  n_above sizes over [N_min, N_shear / m²] (one size: N_shear / m², the nearest);
    below:  n_below sizes over [N_heat m², N_max] (one size: N_heat m², the nearest).
    Sizes an interval cannot hold (N_min, N_max, a narrow window) are left out and named in
    ``notes``.
    """
    theory._check_phi(phi)
    theory._check_alpha(alpha)
    n_inside = _count("n_inside", n_inside, 1)
    n_above = _count("n_above", n_above, 0)
    n_below = _count("n_below", n_below, 0)
    N_min = _count("N_min", N_min, 2)
    N_max = _count("N_max", N_max, N_min + 1)
    if not (np.isfinite(k_margin) and k_margin >= 1.0):
        raise ValueError(f"k_margin must be a factor >= 1, got {k_margin!r}")
    window = theory.size_window(phi, alpha, D)
    m2 = k_margin ** 2
    N_shear, N_heat = float(window.N_shear), float(window.N_heat)
    inside = _integers_in(max(N_shear * m2, N_min), min(N_heat / m2, N_max), n_inside, "centre")
    above = _integers_in(N_min, min(N_shear / m2, N_max), n_above, "hi")
    below = _integers_in(max(N_heat * m2, N_min), N_max, n_below, "lo")
    notes = []
    for label, got, wanted, interval in (
            ("inside", inside, n_inside, f"[{N_shear * m2:.0f}, {N_heat / m2:.0f}]"),
            ("above k*⊥", above, n_above, f"[{N_min}, {N_shear / m2:.0f}]"),
            ("below k*_H", below, n_below, f"[{N_heat * m2:.0f}, {N_max}]")):
        if len(got) < wanted:
            notes.append(f"{label}: {len(got)} of {wanted} sizes fit in N ∈ {interval}")
    return SizeChoice(phi=float(phi), alpha=float(alpha), window=window, above=above,
                      inside=inside, below=below, notes=tuple(notes))


# ---------------------------------------------------------------------- measurement

def shear_noise_threshold(N) -> float:
    """A/v̄0 above which a shear mode is not thermal noise: SHEAR_NOISE_FACTOR/√N."""
    theory._check_positive("N", N)
    return SHEAR_NOISE_FACTOR / math.sqrt(N)


def cluster_threshold(clusters) -> float:
    """Cluster fraction above which a frame has clusters: E_hom + 3 sd_hom (Poisson cells)."""
    return clusters.homogeneous_fraction_mean + CLUSTER_SIGMAS * clusters.homogeneous_fraction_sd


@dataclass(frozen=True)
class RegimeMeasurement:
    regime: str
    shear_amplitude_over_v0: float
    shear_threshold: float
    cluster_fraction: float
    cluster_threshold: float
    density_contrast: float
    homogeneous_contrast: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)

    @classmethod
    def from_dict(cls, entry) -> "RegimeMeasurement":
        """The inverse of as_dict, from JSON (null for a NaN); a missing field is a ValueError."""
        missing = [f for f in cls.__dataclass_fields__ if f not in entry]
        if missing:
            raise ValueError(f"a regime entry needs the fields {missing}, got {sorted(entry)}")
        return cls(regime=str(entry["regime"]), **{
            f: float("nan") if entry[f] is None else float(entry[f])
            for f in cls.__dataclass_fields__ if f != "regime"})


def classify(shear_amplitude_over_v0, N, clusters) -> RegimeMeasurement:
    """The measured regime (module docstring) from A/v̄0 and a structure.ClusterMeasure."""
    a = float(shear_amplitude_over_v0)
    if not (np.isfinite(a) and a >= 0):
        raise ValueError(f"shear_amplitude_over_v0 must be a finite number >= 0, got {a!r}")
    shear_limit = shear_noise_threshold(N)
    cluster_limit = cluster_threshold(clusters)
    if clusters.cluster_fraction > cluster_limit:
        regime = "clusters"
    elif a > shear_limit:
        regime = "shear"
    else:
        regime = "homogeneous"
    return RegimeMeasurement(regime=regime, shear_amplitude_over_v0=a,
                             shear_threshold=shear_limit,
                             cluster_fraction=clusters.cluster_fraction,
                             cluster_threshold=cluster_limit,
                             density_contrast=clusters.density_contrast,
                             homogeneous_contrast=clusters.homogeneous_contrast)


def classify_frame(positions, velocities, L) -> RegimeMeasurement:
    """classify() of one frame: the shear fit of all disks, the clusters of its coarse cells."""
    return classify_frames([SimpleNamespace(positions=positions, velocities=velocities,
                                            box_length=L)])


def classify_frames(frames) -> RegimeMeasurement:
    """classify() of the means over frames (objects with .positions, .velocities,
    .box_length, one box) of A/v̄0 and of the cluster fraction. The one-frame thresholds are
    kept: a mean over frames scatters less, so they are conservative for it."""
    frames = list(frames)
    if not frames:
        raise ValueError("frames: need at least one frame")
    L, N = frames[-1].box_length, len(frames[-1].positions)
    return classify_measured(
        [shear_fits.fit_shear_state(f.positions, f.velocities, L).scaled_amplitude.value
         for f in frames], [structure.cluster_measure(f.positions, L) for f in frames], N)


def classify_measured(shear_amplitudes_over_v0, cluster_measures, N) -> RegimeMeasurement:
    """classify_frames() from what was measured of each frame: its A/v̄0 and its
    structure.ClusterMeasure (analysis/measure/frame_measures.py measures both once a dump)."""
    measures = list(cluster_measures)
    if not measures or len(measures) != len(shear_amplitudes_over_v0):
        raise ValueError(f"need one A/v̄0 and one cluster measure per frame, got "
                         f"{len(shear_amplitudes_over_v0)} and {len(measures)}")
    mean = dataclasses.replace(
        measures[-1], cluster_fraction=float(np.mean([m.cluster_fraction for m in measures])),
        density_contrast=float(np.mean([m.density_contrast for m in measures])))
    return classify(np.mean(shear_amplitudes_over_v0), N, mean)


def _check_late_from(late_from):
    if not (np.isfinite(late_from) and 0 <= late_from <= 1):
        raise ValueError(f"late_from must be a fraction in [0, 1], got {late_from!r}")


def late_frames(frames, late_from=LATE_FROM) -> list:
    """A run's late dumps: the frames with τ ≥ late_from · τ of the last one."""
    _check_late_from(late_from)
    frames = list(frames)
    if not frames:
        raise ValueError("frames: need at least one frame")
    return [f for f in frames if f.tau >= late_from * frames[-1].tau]


def classify_run(run_dir, late_from=LATE_FROM) -> RegimeMeasurement:
    """classify_frames() of a run folder's late dumps, τ ≥ late_from · τ of its last dump."""
    _check_late_from(late_from)      # before reading any dump
    frames = reading.read_frames(run_dir)
    if not frames:
        raise reading.RunFolderError(f"run folder {run_dir} has no readable dumps")
    return classify_frames(late_frames(frames, late_from))


def regime_history(frames) -> list[dict]:
    """classify_frames() of each frame alone: [{"tau", "regime", ...the classifier's numbers
    (RegimeMeasurement)}], in the frames' order. Near a threshold clustering is transient: the
    late-time regime alone misses clusters that formed and dissolved."""
    return [{"tau": float(f.tau), **classify_frames([f]).as_dict()} for f in frames]


def cluster_episode(history) -> dict:
    """Whether a regime history (regime_history) shows clusters, from which τ, and whether they
    dissolved: {"appeared", "first_tau", "dissolved"}; first_tau and dissolved are None when no
    dump has clusters, dissolved True when the last dump's regime is not "clusters"."""
    history = list(history)
    if not history:
        raise ValueError("history: need at least one classified dump")
    taus = [float(h["tau"]) for h in history if h["regime"] == "clusters"]
    appeared = bool(taus)
    return {"appeared": appeared, "first_tau": taus[0] if appeared else None,
            "dissolved": history[-1]["regime"] != "clusters" if appeared else None}


def format_scenes(summary) -> str:
    """summary.json "scenes" (analysis/stages/sweep.py) as a table, one row per (φ, α, N), and the
    agreement count; the seeds' regimes by initial (h homogeneous, s shear, c clusters, -
    not classified); clusters@tau the first τ with clusters per seed (the regime of every
    dump: "scenes" transient_clusters; "-" for a seed without, "?" for a seed not classified
    in time); beta_E the seed mean of E ∝ t^−β over the last decade of t."""
    lines = [f"{'phi':>4} {'alpha':>5} {'N':>5} {'k0':>6} {'k*perp':>6} {'k*H':>6} "
             f"{'theory':>11} {'measured':>11} {'seeds':>9} {'clusters@tau':>14} "
             f"{'A/v0':>6} {'>A_thr':>6} "
             f"{'f_cl':>6} {'>f_thr':>6} {'beta_E':>12}"]
    for e in summary["scenes"]:
        seeds = ",".join(r[0] if r else "-" for r in e.get("regime_seeds", []))
        episodes = e.get("transient_clusters")
        first = ",".join(
            "?" if history is None else "-" if tau is None else f"{tau:g}"
            for tau, history in zip(episodes["first_tau"], e["regime_history"])) \
            if episodes else "-"
        numbers = " ".join(f"{e[k]:6.3f}" if e.get(k) is not None else f"{'-':>6}"
                           for k in ("shear_amplitude_over_v0", "shear_threshold",
                                     "cluster_fraction", "cluster_threshold"))
        beta = e.get("E_decay_exponent") or {}
        beta = (f"{beta['mean']:5.2f}±{beta['sem']:4.2f}"
                if beta.get("mean") is not None and beta.get("sem") is not None else "-")
        lines.append(f"{e['phi']:4.2f} {e['alpha']:5.2f} {e['N']:5d} {e['k0']:6.3f} "
                     f"{e['kstar_perp']:6.3f} {e['kstar_H']:6.3f} {e['regime_theory']:>11} "
                     f"{str(e['regime_measured']):>11} {seeds:>9} {first:>14} {numbers} "
                     f"{beta:>12}")
    agreement = summary["regime_agreement"]
    lines.append(f"# agreement {agreement['agree']}/{agreement['total']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    """python -m analysis regimes RUN...: each run's measured regime beside the theory's;
    python -m analysis regimes --summary SUMMARY: the pipeline's scenes table."""
    import argparse
    import json
    from pathlib import Path


    parser = argparse.ArgumentParser(prog="python -m analysis regimes",
                                     description="Each run's measured regime (homogeneous, shear state, "
                                                 "clusters; from its late dumps) beside the "
                                                 "linear theory's.")
    parser.add_argument("runs", nargs="*", help="run folders")
    parser.add_argument("--summary", help="a pipeline summary.json: print its scenes table")
    args = parser.parse_args(argv)
    if args.summary:
        summary = json.loads(Path(args.summary).read_text())
        if "scenes" not in summary:
            parser.error(f"{args.summary} has no \"scenes\" (written by analysis/stages/sweep.py)")
        print(format_scenes(summary))
        return 0
    if not args.runs:
        parser.error("give run folders or --summary")
    print(f"{'run':<30} {'N':>5} {'alpha':>5} {'theory':>11} {'measured':>11} {'A/v0':>6} "
          f"{'A_thr':>6} {'f_cl':>6} {'f_thr':>6}")
    for run in args.runs:
        settings = reading.read_settings(run)
        N, phi, alpha = int(settings["N"]), float(settings["phi"]), float(settings["alpha"])
        m = classify_run(run)
        print(f"{str(run)[-30:]:<30} {N:5d} {alpha:5.2f} {theory_regime(N, phi, alpha):>11} "
              f"{m.regime:>11} {m.shear_amplitude_over_v0:6.3f} {m.shear_threshold:6.3f} "
              f"{m.cluster_fraction:6.3f} {m.cluster_threshold:6.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
