"""Binary collisions with pair_style ihs/disk: restitution, contact time, tangential velocity.

The reference for "what the discrete collision should give" is an independent Python
re-implementation of velocity Verlet on the normal relative coordinate (the dashpot sees the
half-step velocity, as in LAMMPS): conftest's verlet_restitution. Head-on collisions in LAMMPS
must reproduce it to round-off; its mean over onset phases must converge to alpha as dt -> 0 at
first order.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from conftest import verlet_restitution
from driver.lammps_instance import new_lammps
from pathlib import Path

INPUT = Path(__file__).resolve().parent.parent / "lammps_inputs" / "in.binary_collision"
ALPHAS = [0.1, 0.5, 0.85, 0.99, 1.0]
TC = 0.01


def collide(alpha, nc, phase=0.5, b=0.0, speed=1.0, mass2=1.0, newton="on", style="",
            track_contact=False):
    """Run one collision in LAMMPS; returns velocities before/after, tallies, contact steps."""
    lmp = new_lammps()
    dt = TC / nc
    # the pair is apart at step 3 with a gap of phase*speed*dt, overlapping at step 4
    gap = (3.0 + phase) * speed * dt
    settings = dict(alpha=alpha, tc=TC, nc=nc, speed=speed, b=b, mass2=mass2, newton=newton,
                    gap=f"{gap:.17g}", style=f'"{style}"')
    for name, value in settings.items():
        lmp.command(f"variable {name} index {value}")
    lmp.file(str(INPUT))
    lmp.command("run 0 post no")
    ids = lmp.numpy.extract_atom("id")[:2].copy()
    order = np.argsort(ids)
    v0 = lmp.numpy.extract_atom("v")[:2, :2].copy()[order]
    steps_total = int(math.ceil(3 + 2.0 * nc + 4))
    contact_steps = 0
    if track_contact:
        for _ in range(steps_total):
            lmp.command("run 1 pre no post no")
            contact_steps += lmp.numpy.extract_compute("cp", 0, 1)[2] > 0
    else:
        lmp.command(f"run {steps_total} post no")
    v1 = lmp.numpy.extract_atom("v")[:2, :2].copy()[order]
    tallies = lmp.numpy.extract_compute("cp", 0, 1).copy()
    lmp.close()
    return dict(v0=v0, v1=v1, collisions=tallies[0], dissipated=tallies[1],
                contact_steps=contact_steps, masses=np.array([1.0, mass2]))


def normal_restitution(result, b=0.0):
    n = np.array([math.sqrt(1.0 - b * b), b])   # from disk 1 to disk 2 at contact
    vr0 = result["v0"][1] - result["v0"][0]
    vr1 = result["v1"][1] - result["v1"][0]
    return -(vr1 @ n) / (vr0 @ n)


@pytest.mark.parametrize("alpha", ALPHAS)
@pytest.mark.parametrize("nc", [10, 50])
def test_head_on_matches_discrete_verlet(alpha, nc):
    # Same arithmetic up to round-off: 1e-9 relative covers ~1e3 steps of 1e-16 errors with margin.
    for phase in (0.1, 0.5, 0.9):
        res = collide(alpha, nc, phase, style="restitution_tolerance 10")
        assert res["collisions"] == 1.0
        assert_allclose(normal_restitution(res), verlet_restitution(alpha, nc, phase), rtol=1e-9)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_restitution_converges_to_alpha_first_order(alpha):
    # Mean over evenly spread onset phases (what a gas sees). The O(dt) error halves when dt
    # halves, so the Richardson estimate 2 e(2n) - e(n) removes it; what is left is O(dt^2) plus
    # the phase-sampling error of 16 phases, both below 1e-3 relative at n >= 100 for alpha >= 0.1.
    phases = (np.arange(16) + 0.5) / 16
    means = {}
    for nc in (100, 200):
        e = [normal_restitution(collide(alpha, nc, p, style="restitution_tolerance 10")) for p in phases]
        means[nc] = np.mean(e)
    richardson = 2 * means[200] - means[100]
    assert abs(richardson - alpha) / alpha < 1e-3
    assert abs(means[200] - alpha) <= abs(means[100] - alpha) + 1e-6


@pytest.mark.parametrize("alpha", [0.1, 0.5, 0.85])
@pytest.mark.parametrize("nc", [10, 20])
def test_calibrated_damping_gives_alpha_at_few_steps(alpha, nc):
    # calibrate yes tunes the dashpot so the mean over the same 64 onset phases is alpha. That
    # mean jumps where one phase's contact gains or loses a step (a jump of at most ~2 alpha/nc
    # in one of 64 terms), so it is exact only up to 2/(64 nc) relative.
    phases = (np.arange(64) + 0.5) / 64
    e = [normal_restitution(collide(alpha, nc, p, style="calibrate yes")) for p in phases]
    assert_allclose(np.mean(e), alpha, rtol=2.0 / (64 * nc))
    uncalibrated = [normal_restitution(collide(alpha, nc, p, style="restitution_tolerance 10"))
                    for p in phases]
    assert abs(np.mean(e) - alpha) < abs(np.mean(uncalibrated) - alpha)


@pytest.mark.parametrize("nc", [10, 20, 50])
def test_contact_time(nc):
    # The overlap is positive on round(t_c / dt) steps, +-1 for the onset and end phases.
    res = collide(0.85, nc, phase=0.5, track_contact=True)
    assert abs(res["contact_steps"] - nc) <= 1


@pytest.mark.parametrize("b", [0.3, 0.7])
def test_oblique_keeps_tangential_velocity(b):
    res = collide(0.85, 50, phase=0.5, b=b)
    t = np.array([-b, math.sqrt(1.0 - b * b)])     # tangent at contact
    vr0 = res["v0"][1] - res["v0"][0]
    vr1 = res["v1"][1] - res["v1"][0]
    # smooth disks: the force is central, so the tangential relative velocity changes only by
    # the rotation of the normal during the contact (the contact point moves by ~ overlap):
    # bounded by |v_n| * max_overlap ~ speed * (speed*t_c/pi) per unit length, here < 1e-2.
    assert abs(vr1 @ t - vr0 @ t) < 1e-2 * abs(vr0 @ t)
    # the total momentum is untouched to round-off
    p0 = (res["masses"][:, None] * res["v0"]).sum(axis=0)
    p1 = (res["masses"][:, None] * res["v1"]).sum(axis=0)
    assert_allclose(p1, p0, atol=1e-14)


def test_unequal_masses_same_restitution():
    # k and c scale with m_eff in the contact-time form, so the restitution does not depend on
    # the mass ratio: the relative motion obeys the same discrete map.
    res = collide(0.85, 50, phase=0.5, mass2=3.0)
    assert_allclose(normal_restitution(res), verlet_restitution(0.85, 50, 0.5), rtol=1e-9)
    p0 = (res["masses"][:, None] * res["v0"]).sum(axis=0)
    p1 = (res["masses"][:, None] * res["v1"]).sum(axis=0)
    assert_allclose(p1, p0, atol=1e-14)


@pytest.mark.parametrize("alpha", [0.5, 0.85, 0.99])
@pytest.mark.parametrize("nc", [20, 100])
def test_dissipation_tally_equals_kinetic_energy_lost(alpha, nc):
    # The tally integrates c v_n^2 dt with the half-step v_n (midpoint rule); onset and end of
    # the contact are resolved to one step, so the tally is off by O(1/nc) of the loss: < 2/nc.
    res = collide(alpha, nc, phase=0.5, style="restitution_tolerance 0.05")
    m = res["masses"][:, None]
    lost = 0.5 * (m * res["v0"] ** 2).sum() - 0.5 * (m * res["v1"] ** 2).sum()
    assert abs(res["dissipated"] - lost) <= 2.0 / nc * lost


def test_newton_off_gives_same_collision():
    on = collide(0.85, 20, phase=0.3, newton="on")
    off = collide(0.85, 20, phase=0.3, newton="off")
    assert_allclose(off["v1"], on["v1"], rtol=0, atol=1e-14)
    assert off["collisions"] == on["collisions"] == 1.0


def test_three_dimensional_collision_same_restitution():
    # the force is central and written for x, y, z: in 3D a head-on collision along a diagonal
    # follows the same discrete map as in 2D
    lmp = new_lammps()
    nc, phase = 20, 0.4
    dt = TC / nc
    gap = (3.0 + phase) * dt
    d = (1.0 + gap) / math.sqrt(3.0)
    for line in ["units lj", "dimension 3", "boundary p p p", "atom_style atomic", "atom_modify map array",
                 "comm_modify vel yes", "region box block 0 10 0 10 0 10", "create_box 1 box",
                 "create_atoms 1 single 4 4 4 units box",
                 f"create_atoms 1 single {4 + d!r} {4 + d!r} {4 + d!r} units box", "mass 1 1.0",
                 "pair_style ihs/disk", "pair_coeff * * restitution 0.85 contact_time 0.01 diameter 1",
                 f"timestep {dt!r}", "group a id 1", "group b id 2",
                 f"velocity a set {0.5 / math.sqrt(3)!r} {0.5 / math.sqrt(3)!r} {0.5 / math.sqrt(3)!r} units box",
                 f"velocity b set {-0.5 / math.sqrt(3)!r} {-0.5 / math.sqrt(3)!r} {-0.5 / math.sqrt(3)!r} units box",
                 "fix integrate all nve", f"run {3 + 2 * nc + 4}"]:
        lmp.command(line)
    ids = lmp.numpy.extract_atom("id")[:2]
    v = lmp.numpy.extract_atom("v")[:2][np.argsort(ids)]
    lmp.close()
    n = np.ones(3) / math.sqrt(3.0)
    e = (v[1] - v[0]) @ n          # incoming relative normal speed was -1
    assert_allclose(e, verlet_restitution(0.85, nc, phase), rtol=1e-9)


# ---------------------------------------------------------------- single(): pair/local, pair_write
def two_overlapping_disks(overlap, approach, alpha=0.85, nc=50, mass2=1.0):
    """The binary-collision scene with the disks overlapping by `overlap` and closing at
    `approach` (relative normal speed), at step 0 after a set-up (forces of compute())."""
    lmp = new_lammps()
    settings = dict(alpha=alpha, tc=TC, nc=nc, speed=approach, b=0.0, mass2=mass2, newton="on",
                    gap=f"{-overlap!r}", style='""')
    for name, value in settings.items():
        lmp.command(f"variable {name} index {value}")
    lmp.file(str(INPUT))
    lmp.command("compute pl all pair/local dist force fx eng")
    lmp.command("run 0 post no")
    return lmp


def spring_dashpot(alpha, overlap, vn, m_eff):
    """k overlap - c vn of the contact-time form: k = m_eff (π² + ln²α)/t_c², c = −2 m_eff ln α/t_c."""
    log_a = math.log(alpha)
    return m_eff * (math.pi ** 2 + log_a ** 2) / TC ** 2 * overlap - m_eff * -2.0 * log_a / TC * vn


# closing and separating pairs (two disks overlapping at rest are refused at set-up: a collision
# in progress needs a relative speed)
@pytest.mark.parametrize("approach, mass2", [(1.0, 1.0), (1.0, 3.0), (-0.5, 1.0)])
def test_pair_local_gives_the_force_of_two_overlapping_disks(approach, mass2):
    from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY
    overlap = 0.003
    lmp = two_overlapping_disks(overlap, approach, mass2=mass2)
    rows = np.array(lmp.numpy.extract_compute("pl", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)).reshape(-1, 4)
    ids = lmp.numpy.extract_atom("id")[:2]
    f = lmp.numpy.extract_atom("f")[:2, :2][np.argsort(ids)]      # what compute() applied
    lmp.close()
    assert rows.shape == (1, 4)
    dist, force, fx, eng = rows[0]
    assert_allclose(dist, 1.0 - overlap, rtol=1e-12)
    m_eff = mass2 / (1.0 + mass2)
    # disk 2 sits at +x: the normal velocity (del = x1 - x2, v1 - v2) is -approach
    expected = spring_dashpot(0.85, 1.0 - dist, -approach, m_eff)
    assert_allclose(force, expected, rtol=1e-12)
    # the same force as the pair style's compute(): on disk 1 along -x, to round-off
    assert_allclose(fx, f[0, 0], rtol=1e-12)
    assert_allclose(-fx, f[1, 0], rtol=1e-12)
    k = m_eff * (math.pi ** 2 + math.log(0.85) ** 2) / TC ** 2
    assert_allclose(eng, 0.5 * k * (1.0 - dist) ** 2, rtol=1e-12)


def test_pair_write_is_the_spring_at_rest(tmp_path):
    # pair_write passes placeholder atoms (no velocities): the force of a pair at rest, k overlap;
    # beyond contact nothing
    lmp = two_overlapping_disks(0.0, 1.0)
    table = tmp_path / "table.txt"
    lmp.command(f"pair_write 1 1 51 r 0.95 1.05 {table} IHS")
    lmp.close()
    rows = np.loadtxt(table, skiprows=5)
    r, e, f = rows[:, 1], rows[:, 2], rows[:, 3]
    k = 0.5 * (math.pi ** 2 + math.log(0.85) ** 2) / TC ** 2
    inside = r < 1.0
    assert inside.sum() == 25
    assert_allclose(f[inside], k * (1.0 - r[inside]), rtol=1e-12)
    assert_allclose(e[inside], 0.5 * k * (1.0 - r[inside]) ** 2, rtol=1e-12)
    assert np.all(f[~inside] == 0.0) and np.all(e[~inside] == 0.0)
