// Pure math of the velocity rescaling (no LAMMPS types): the clocks, the collision-rate model,
// the rescaling rule and the record schedule that fix ihs/rescale runs. The one implementation
// (the driver reads the fix's values; tests/test_fix_rescale.py checks them).
//
// Hard disks have no energy scale, so multiplying every velocity by s changes nothing but the
// time scale. The fix keeps the simulation's collision rate (or energy) near its reference value
// and records lambda = v_sim / v_real. Real quantities: v = v_sim/lambda, E = E_sim/lambda^2,
// dt = lambda dt_sim; tau = 2 (binary collisions) / N is unaffected.
//
// lambda grows by ~1e5 over a run and there may be 1e6+ rescalings, so log lambda, the real time
// and the dissipated energy are Neumaier-compensated sums, and real energies are formed as
// exp(log E_sim - 2 log lambda), finite far below T ~ 1e-20.
//
// Rules (the factor s applied at a rescaling):
//  OMEGA (default): s = omega_ref / omega_hat, omega_hat = c_hat sqrt(E_sim) the current
//    collision rate, c_hat the measured omega_sim / sqrt(E_sim) smoothed over smoothing_tau
//    collisions per particle (RateModel). Keeps kappa = t_c omega_sim, the accuracy parameter,
//    constant in every state, including the late shear state where the flow carries most of the
//    energy. Capped at E_sim <= MAX_ENERGY_OVER_T_REF T_ref (below).
//  ENERGY: s = sqrt(T_ref / E_sim), E_sim the kinetic energy per particle (flow included). Exact
//    and noise free, but in the shear state E ~ 4 T, so it halves omega_sim and kappa there.
//  NONE: s = 1 (for tests: the unrescaled soft-disk run).
// Any s leaves the hard-disk trajectory unchanged, so the noise of OMEGA costs no accuracy.

#ifndef IHS_DISK_RESCALE_KERNELS_H
#define IHS_DISK_RESCALE_KERNELS_H

#include <algorithm>
#include <cmath>

namespace IHSRescale {

enum Rule { OMEGA = 0, ENERGY = 1, NONE = 2 };

// The omega rule keeps the collision rate, so when nearly all the energy sits in a collective
// flow that hardly collides (a late, strongly sheared small system), it would inflate the sim
// velocities without bound until atoms jump across the box ("Lost atoms", seen at N = 100,
// tau ~ 800). The sim energy is capped instead: the realised kappa then falls below the set one,
// which the time series shows.
constexpr double MAX_ENERGY_OVER_T_REF = 50.0;

// Neumaier-compensated running sum (error O(eps) independent of the number of terms).
struct CompensatedSum {
  double total = 0.0, compensation = 0.0;
  void add(double value)
  {
    const double t = total + value;
    if (std::fabs(total) >= std::fabs(value))
      compensation += (total - t) + value;
    else
      compensation += (value - t) + total;
    total = t;
  }
  double value() const { return total + compensation; }
};

// The simulation collision rate as omega_sim = c sqrt(E_sim), c measured and smoothed.
// c = omega / sqrt(E) is invariant under rescaling and does not change as the gas cools; it
// drifts only as the state changes (the shear flow halves it). Smoothing c rather than omega
// has no lag bias from the cooling (a smoothed omega lags by gamma0 smoothing_tau: 13% at
// alpha = 0.85 over 2 collisions). c is a ratio of exponentially forgotten sums,
// c = sum dtau / sum sqrt(E) dt_sim, forgetting over smoothing_tau *expected* collisions per
// particle (weighting each chunk's rate by its observed dtau would bias c upwards when chunks
// hold few collisions). Prior: ratio0 with the weight of smoothing_tau collisions per particle.
struct RateModel {
  double collision_sum = 0.0, exposure_sum = 0.0, smoothing_tau = 1.0;
  void start(double ratio0, double smoothing)
  {
    smoothing_tau = smoothing;
    collision_sum = smoothing;
    exposure_sum = smoothing / ratio0;
  }
  double ratio() const { return collision_sum / exposure_sum; }
  // one chunk without rescaling inside it: dtau collisions per particle in dt_sim
  void update(double dtau, double dt_sim, double energy_start, double energy_end)
  {
    if (dt_sim <= 0.0) return;
    // mean of sqrt(E) over the chunk, for E decaying exponentially across it
    const double exposure = 0.5 * (std::sqrt(energy_start) + std::sqrt(energy_end)) * dt_sim;
    const double forget = std::exp(-ratio() * exposure / smoothing_tau);
    collision_sum = collision_sum * forget + dtau;
    exposure_sum = exposure_sum * forget + exposure;
  }
  double omega(double energy_sim) const { return ratio() * std::sqrt(energy_sim); }
};

// Cumulative log lambda, real time t = sum lambda dt_sim and real dissipated energy per particle.
struct Clocks {
  CompensatedSum log_lambda, time, dissipated;
  double lambda() const { return std::exp(log_lambda.value()); }
  // one chunk of n_steps at constant lambda; dissipated_sim the drop of kinetic + spring energy
  // (sim units, whole system). It can be slightly negative (alpha = 1: velocity Verlet's bounded
  // spring-energy oscillation; the rescaling's change of the spring energy in contacts): kept
  // with its sign, its magnitude formed in log space.
  void advance(double n_steps, double dt_sim, double dissipated_sim, double natoms)
  {
    const double ll = log_lambda.value();
    time.add(std::exp(ll) * (n_steps * dt_sim));
    if (dissipated_sim != 0.0) {
      const double magnitude = std::exp(std::log(std::fabs(dissipated_sim) / natoms) - 2.0 * ll);
      dissipated.add(std::copysign(magnitude, dissipated_sim));
    }
  }
  void rescale(double s) { log_lambda.add(std::log(s)); }
  double real_energy(double energy_sim) const
  {
    if (energy_sim <= 0.0) return 0.0;
    return std::exp(std::log(energy_sim) - 2.0 * log_lambda.value());
  }
};

// The factor s of the rule; omega_sim the predicted current collision rate of the simulation.
inline double rescaling_factor(int rule, double omega_ref, double T_ref, double omega_sim,
                               double energy_sim)
{
  if (rule == OMEGA)
    return std::min(omega_ref / omega_sim, std::sqrt(MAX_ENERGY_OVER_T_REF * T_ref / energy_sim));
  if (rule == ENERGY) return std::sqrt(T_ref / energy_sim);
  return 1.0;
}

// tau of record `index` (>= 1; record 0 is tau = 0): log spaced from `first` with
// `per_decade` records per decade until consecutive records are `spacing` apart, then evenly
// `spacing` apart. The same schedule as driver.settings.RunSettings.record_tau (tested equal).
inline double record_tau(long index, double first, int per_decade, double spacing)
{
  const double ratio = std::pow(10.0, 1.0 / per_decade);
  const double switch_at =
      std::max(0.0, std::ceil(std::log(spacing / (first * (ratio - 1.0))) / std::log(ratio)));
  if (index - 1 <= switch_at) return first * std::pow(ratio, static_cast<double>(index - 1));
  return first * std::pow(ratio, switch_at) + (index - 1 - switch_at) * spacing;
}

}    // namespace IHSRescale

#endif
