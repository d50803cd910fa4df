#pragma once
// Thermal coarse-grained molecular dynamics (CGMD), the paper's path (Eq. 13): Newton's equation
// m x_n'' = -dF/dx_n + f_n^ext for every junction, with F the energy of Eq. 1 and the same
// Problem (value and gradient) the minimizers use. The external forces are the Problem's dead
// loads. The mass m is fictitious (the paper: 1e7 Da), so the dynamics is only a way of
// sampling the energy landscape at temperature T; its time scale means nothing physical.
//
// Integrator: the 6-value Gear predictor-corrector for second-order equations (Allen &
// Tildesley 1987, Sec. 3.2 and App. E), with the corrector coefficients for forces that depend
// on positions only, 3/16, 251/360, 1, 11/18, 1/6, 1/60. It is fifth order (the global error of
// a smooth trajectory falls as dt^5; tests/minimizers/test_cgmd.cpp measures it). On a harmonic
// mode of angular frequency omega it is stable (the energy of the mode does not grow) for
// omega dt below about 0.32; above, the oscillation grows, slowly up to 0.4 and exponentially
// beyond.
//
// Thermostat: Berendsen et al. (1984) velocity rescaling, v <- lambda v after every step with
// lambda^2 = 1 + (dt / tau) (T0 / T - 1); the paper's tau is 300 steps at T0 = 300 K. With
// T0 = 0 every step multiplies the velocities by sqrt(1 - dt / tau): a damped run, the
// zero-temperature path to a minimum. Without a thermostat (tau = 0) the run is
// microcanonical and its total energy is conserved to the integrator's accuracy.
//
// Time step rule (default): dt = omega_dt / omega_max, omega_max = sqrt(lambda_max / m) the
// highest angular frequency of the network at its start, lambda_max the largest eigenvalue of
// the exact Hessian (Lanczos, Spectra). omega_dt = 0.1 keeps the stiffest mode well inside the
// stability limit (0.32) and its energy error below 1e-6 per period; the softer modes, which
// carry the shape, are integrated far more accurately. omega_dt may be at most 0.3.
//
// Units: nm, pN, ns; masses in pN ns^2/nm (1 Da = 1.66053906660e-6 pN ns^2/nm, so the paper's
// 1e7 Da is 16.6 pN ns^2/nm), kinetic energy in pN nm, temperature in K.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>

#include "minimizers/problem.hpp"
#include "minimizers/solver.hpp"

namespace erythro::minimizers {

inline constexpr double kPnNs2PerNmPerDalton = 1.66053906660e-6;  // 1 Da in pN ns^2 / nm
inline constexpr double kBoltzmannPnNmPerK = 1.380649e-2;         // kB in pN nm / K

struct CgmdSettings {
  double mass_Da = 1e7;           // fictitious junction mass (the paper's)
  double temperature_K = 300;     // Berendsen target T0; 0: a damped run
  double thermostat_steps = 300;  // Berendsen time constant tau in steps; 0: no thermostat
  double initial_temperature_K = std::numeric_limits<double>::quiet_NaN();  // NaN: T0
  double dt_ns = 0;       // 0: omega_dt / omega_max (the rule above)
  double omega_dt = 0.1;  // the rule's omega_max dt
  uint64_t seed = 1;      // of the Maxwell-Boltzmann velocities
  // The run stops as unstable when the total energy (kinetic + potential) exceeds its start by
  // more than blowup_factor * (n_dof / 2) kB max(T0, T_initial, 300 K): a thermostat adds at
  // most about (n_dof / 2) kB T0, and the energy of an unstable integration grows exponentially.
  double blowup_factor = 20;
};

// The state of the integrator: everything a restarted run needs to continue the same trajectory
// bit for bit. r holds the scaled time derivatives of the positions (3N each),
//   r.col(k) = dt^k / k! d^k x / dt^k,  k = 0..5,
// so col(0) is x and col(1) is dt v.
struct GearState {
  int64_t step = 0;
  double dt_ns = 0;
  Eigen::MatrixXd r;  // 3N x 6
};

// The largest eigenvalue of the exact Hessian at x in magnitude (pN/nm), by Lanczos (Spectra)
// on H = S + U C U^T applied through its factors; x must be in the domain.
double largest_hessian_eigenvalue(const Problem& problem, const Eigen::VectorXd& x);
// The time step of the rule above (ns).
double cgmd_time_step(const Problem& problem, const Eigen::VectorXd& x, const CgmdSettings& s);

class Cgmd {
 public:
  // A new run from x (feasible), with Maxwell-Boltzmann velocities at the initial temperature
  // (seeded; centre-of-mass motion removed; rescaled to exactly that temperature) and the
  // accelerations of the forces at x. Throws erythro::Error if x is outside the domain.
  Cgmd(const Problem& problem, const Eigen::VectorXd& x, const CgmdSettings& settings);
  // A run continued from a saved state (same problem and settings).
  Cgmd(const Problem& problem, GearState state, const CgmdSettings& settings);

  // One predictor-corrector step and the thermostat. False if the step failed (the predicted
  // positions left the energy's domain, e.g. a link reached Lmax; a non-finite force; or the
  // energy blew up); failure() then says why and the state is that before the step.
  bool step();
  const std::string& failure() const { return failure_; }

  const GearState& state() const { return state_; }
  int64_t steps() const { return state_.step; }
  double dt_ns() const { return state_.dt_ns; }
  double time_ns() const { return state_.step * state_.dt_ns; }
  Eigen::VectorXd positions() const { return state_.r.col(0); }
  Eigen::VectorXd velocities() const { return state_.r.col(1) / state_.dt_ns; }  // nm/ns
  double mass() const { return mass_; }                                          // pN ns^2 / nm
  // Degrees of freedom of the temperature: 3N - 3 (the centre of mass is at rest and stays so,
  // since the internal forces and the tweezers' opposite loads sum to zero).
  int degrees_of_freedom() const { return static_cast<int>(state_.r.rows()) - 3; }
  double kinetic_energy() const;  // pN nm
  double temperature_K() const;
  // Potential energy (Eq. 1 with the loads' work) at the current positions, and the force
  // residual there: one extra evaluation, so call it at sampling intervals only.
  double potential_energy(Residual* residual = nullptr) const;
  // Potential energy at the last step's predicted positions (no extra evaluation).
  double predicted_potential_energy() const { return predicted_energy_; }

 private:
  const Problem& problem_;
  CgmdSettings settings_;
  GearState state_;
  double mass_ = 0, energy_limit_ = std::numeric_limits<double>::infinity();
  double predicted_energy_ = 0;
  std::string failure_;
  Eigen::MatrixXd trial_;
  Eigen::VectorXd gradient_;
  void set_energy_limit();
};

// Binary checkpoints: the Gear state and a caller's text (e.g. JSON with its settings and
// samples), written atomically. read_checkpoint throws erythro::Error naming the file if it is
// missing, truncated or not a checkpoint of `dimension` coordinates.
void write_checkpoint(const std::string& path, const GearState& state, const std::string& text);
GearState read_checkpoint(const std::string& path, int dimension, std::string* text);

// The paper's zero-temperature path as a minimizer: CGMD from rest with the Berendsen thermostat
// at T0 = 0, so every step damps the velocities by sqrt(1 - dt / tau), stopped on the
// tolerances. The force residual costs an extra evaluation, so it is measured every
// `check_every` steps; max_iterations counts steps. Slow on soft shape modes (they are
// overdamped; docs/studies.md, "CGMD against minimization"); kept as the reference for the
// paper's way of finding quasi-static shapes, and for the run-time study.
struct DampedCgmdOptions {
  Tolerances tolerances;
  double mass_Da = 1e7;
  double dt_ns = 0, omega_dt = 0.1;  // the CGMD time-step rule (CgmdSettings)
  double thermostat_steps = 300;     // tau, in steps
  int check_every = 10;
  ProgressCallback progress;  // every `progress_every` steps
  int progress_every = 1000;
};
Report damped_cgmd(const Problem& problem, Eigen::VectorXd& x,
                   const DampedCgmdOptions& options = {});

}  // namespace erythro::minimizers
