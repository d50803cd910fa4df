#include "minimizers/cgmd.hpp"

#include <Spectra/SymEigsSolver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "base/format.hpp"

namespace erythro::minimizers {

namespace {

// Gear's corrector coefficients for second-order equations with 6 values (Allen & Tildesley
// 1987, Table E.1, forces independent of the velocities).
constexpr double kCorrector[6] = {3.0 / 16, 251.0 / 360, 1.0, 11.0 / 18, 1.0 / 6, 1.0 / 60};

// H v in Spectra's operator interface.
class HessianOp {
 public:
  using Scalar = double;
  explicit HessianOp(const core::Hessian& H) : H_(H) {}
  Eigen::Index rows() const { return H_.sparse.rows(); }
  Eigen::Index cols() const { return H_.sparse.cols(); }
  void perform_op(const double* in, double* out) const {
    Eigen::Map<Eigen::VectorXd>(out, rows()) =
        H_.apply(Eigen::Map<const Eigen::VectorXd>(in, rows()));
  }

 private:
  const core::Hessian& H_;
};

}  // namespace

double largest_hessian_eigenvalue(const Problem& problem, const Eigen::VectorXd& x) {
  core::Hessian H;
  if (!problem.hessian(x, H, core::HessianKind::exact))
    throw Error("cgmd: the start is outside the energy's domain: " +
                problem.describe_infeasibility(x));
  HessianOp op(H);
  const int n = static_cast<int>(op.rows());
  if (n < 3) throw Error("cgmd: the problem has no coordinates");
  // The top of the spectrum converges in a few Lanczos restarts; 1e-4 relative is far more than
  // a time-step rule needs.
  Spectra::SymEigsSolver<HessianOp> eigs(op, 1, std::min(n, 30));
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-4);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw Error("cgmd: Lanczos did not find the largest Hessian eigenvalue");
  return std::abs(eigs.eigenvalues()[0]);
}

double cgmd_time_step(const Problem& problem, const Eigen::VectorXd& x, const CgmdSettings& s) {
  if (s.dt_ns > 0) return s.dt_ns;
  if (!(s.omega_dt > 0 && s.omega_dt <= 0.3))
    throw Error("cgmd: omega_dt = " + format_number(s.omega_dt, 4) +
                " is outside (0, 0.3]: the Gear integrator is unstable beyond omega dt = 0.32");
  const double omega_max =
      std::sqrt(largest_hessian_eigenvalue(problem, x) / (s.mass_Da * kPnNs2PerNmPerDalton));
  return s.omega_dt / omega_max;
}

namespace {

void check_settings(const CgmdSettings& s) {
  auto bad = [](const char* what, double v, const char* rule) {
    throw Error(std::string("cgmd: ") + what + " = " + format_number(v, 4) + " must be " + rule);
  };
  if (!(s.mass_Da > 0 && std::isfinite(s.mass_Da))) bad("mass_Da", s.mass_Da, "positive");
  if (!(s.temperature_K >= 0 && std::isfinite(s.temperature_K)))
    bad("temperature_K", s.temperature_K, "at least 0");
  if (!(s.thermostat_steps == 0 || s.thermostat_steps >= 1))
    bad("thermostat_steps", s.thermostat_steps, "0 (no thermostat) or at least 1");
  if (!std::isnan(s.initial_temperature_K) &&
      !(s.initial_temperature_K >= 0 && std::isfinite(s.initial_temperature_K)))
    bad("initial_temperature_K", s.initial_temperature_K, "at least 0");
  if (!(s.dt_ns >= 0 && std::isfinite(s.dt_ns))) bad("dt_ns", s.dt_ns, "at least 0 (0: the rule)");
  if (!(s.blowup_factor > 0)) bad("blowup_factor", s.blowup_factor, "positive");
}

}  // namespace

Cgmd::Cgmd(const Problem& problem, const Eigen::VectorXd& x, const CgmdSettings& s)
    : problem_(problem), settings_(s) {
  check_settings(s);
  mass_ = s.mass_Da * kPnNs2PerNmPerDalton;
  const int n = problem.dimension();
  if (x.size() != n) throw Error("cgmd: the start has the wrong number of coordinates");
  const double e = problem.value(x, &gradient_);
  if (!std::isfinite(e))
    throw Error("cgmd: the start is outside the energy's domain: " +
                problem.describe_infeasibility(x));
  const double dt = cgmd_time_step(problem, x, s);
  state_.dt_ns = dt;
  state_.r = Eigen::MatrixXd::Zero(n, 6);
  state_.r.col(0) = x;
  // Maxwell-Boltzmann velocities: each component normal with variance kB T / m.
  const double T = std::isnan(s.initial_temperature_K) ? s.temperature_K : s.initial_temperature_K;
  if (T > 0 && n > 3) {
    std::mt19937_64 rng(s.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = normal(rng);
    // No centre-of-mass motion: the temperature counts 3N - 3 degrees of freedom.
    const Eigen::Vector3d mean = v.reshaped(3, n / 3).rowwise().mean();
    v.reshaped(3, n / 3).colwise() -= mean;
    const double T_now = mass_ * v.squaredNorm() / (degrees_of_freedom() * kBoltzmannPnNmPerK);
    state_.r.col(1) = dt * std::sqrt(T / T_now) * v;
  }
  state_.r.col(2) = (0.5 * dt * dt / mass_) * -gradient_;
  predicted_energy_ = e;
  set_energy_limit();
}

Cgmd::Cgmd(const Problem& problem, GearState state, const CgmdSettings& s)
    : problem_(problem), settings_(s), state_(std::move(state)) {
  check_settings(s);
  mass_ = s.mass_Da * kPnNs2PerNmPerDalton;
  if (state_.r.rows() != problem.dimension() || state_.r.cols() != 6 || !(state_.dt_ns > 0))
    throw Error("cgmd: the saved state does not fit the problem");
  predicted_energy_ = problem.value(state_.r.col(0), nullptr);
  if (!std::isfinite(predicted_energy_))
    throw Error("cgmd: the saved state is outside the energy's domain: " +
                problem.describe_infeasibility(state_.r.col(0)));
  set_energy_limit();
}

void Cgmd::set_energy_limit() {
  // The allowance of the blow-up test (see CgmdSettings::blowup_factor), from the state at
  // construction; a restarted run recomputes it from the restart, which is as good a reference.
  const double T =
      std::max({settings_.temperature_K,
                std::isnan(settings_.initial_temperature_K) ? 0.0 : settings_.initial_temperature_K,
                temperature_K(), 300.0});
  energy_limit_ = predicted_energy_ + kinetic_energy() +
                  settings_.blowup_factor * 0.5 * degrees_of_freedom() * kBoltzmannPnNmPerK * T;
}

double Cgmd::kinetic_energy() const {
  return 0.5 * mass_ * state_.r.col(1).squaredNorm() / (state_.dt_ns * state_.dt_ns);
}

double Cgmd::temperature_K() const {
  const int dof = degrees_of_freedom();
  return dof > 0 ? 2 * kinetic_energy() / (dof * kBoltzmannPnNmPerK) : 0.0;
}

double Cgmd::potential_energy(Residual* r) const {
  Eigen::VectorXd g;
  const double e = problem_.value(state_.r.col(0), r ? &g : nullptr);
  if (r) *r = std::isfinite(e) ? residual(g) : Residual{};
  return e;
}

bool Cgmd::step() {
  const double dt = state_.dt_ns;
  // Predictor: the Taylor series of every derivative, r_i <- sum_{j >= i} C(j, i) r_j, by
  // repeated pairwise sums (the Pascal triangle).
  trial_ = state_.r;
  for (int i = 0; i < 5; ++i)
    for (int j = 4; j >= i; --j) trial_.col(j) += trial_.col(j + 1);
  const double e = problem_.value(trial_.col(0), &gradient_);
  const std::string at = "step " + std::to_string(state_.step + 1) + ": ";
  if (!std::isfinite(e)) {
    failure_ = at + "the predicted positions left the energy's domain (" +
               problem_.describe_infeasibility(trial_.col(0)) + "); dt = " + format_number(dt, 4) +
               " ns is too large for this run, or the loads pull the network apart";
    return false;
  }
  if (!gradient_.allFinite()) {
    failure_ = at + "non-finite forces";
    return false;
  }
  // Corrector: the error in the scaled acceleration, fed back into every derivative.
  const Eigen::VectorXd delta = (0.5 * dt * dt / mass_) * -gradient_ - trial_.col(2);
  for (int i = 0; i < 6; ++i) trial_.col(i) += kCorrector[i] * delta;
  // Berendsen velocity rescaling towards T0.
  if (settings_.thermostat_steps > 0) {
    const double ke = 0.5 * mass_ * trial_.col(1).squaredNorm() / (dt * dt);
    const double T =
        degrees_of_freedom() > 0 ? 2 * ke / (degrees_of_freedom() * kBoltzmannPnNmPerK) : 0.0;
    const double T0 = settings_.temperature_K;
    // lambda^2 = 1 + (1 / tau) (T0 / T - 1), tau in steps; at T = 0 there is nothing to scale.
    // Clamped to [0.8, 1.25] so that one step never changes the kinetic energy wildly (the
    // usual practice; it matters only far from T0).
    if (T > 0) {
      const double l2 = 1 + (T0 / T - 1) / settings_.thermostat_steps;
      trial_.col(1) *= std::clamp(std::sqrt(std::max(l2, 0.0)), 0.8, 1.25);
    }
  }
  const double ke = 0.5 * mass_ * trial_.col(1).squaredNorm() / (dt * dt);
  if (!std::isfinite(ke) || e + ke > energy_limit_) {
    failure_ = at + "the energy blew up (kinetic + potential " + format_number(e + ke, 4) +
               " pN nm, limit " + format_number(energy_limit_, 4) +
               "): dt = " + format_number(dt, 4) +
               " ns is too large for the stiffest mode; use a smaller omega_dt or dt";
    return false;
  }
  std::swap(state_.r, trial_);
  ++state_.step;
  predicted_energy_ = e;
  return true;
}

namespace {

constexpr char kMagic[16] = "erythro-cgmd-1\n";

}  // namespace

void write_checkpoint(const std::string& path, const GearState& s, const std::string& text) {
  write_atomically(
      path,
      [&](std::ostream& os) {
        const int64_t rows = s.r.rows(), size = static_cast<int64_t>(text.size());
        os.write(kMagic, sizeof kMagic);
        os.write(reinterpret_cast<const char*>(&rows), sizeof rows);
        os.write(reinterpret_cast<const char*>(&s.step), sizeof s.step);
        os.write(reinterpret_cast<const char*>(&s.dt_ns), sizeof s.dt_ns);
        os.write(reinterpret_cast<const char*>(s.r.data()),
                 static_cast<std::streamsize>(sizeof(double) * s.r.size()));
        os.write(reinterpret_cast<const char*>(&size), sizeof size);
        os.write(text.data(), size);
      },
      true);
}

GearState read_checkpoint(const std::string& path, int dimension, std::string* text) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw Error(path + ": cannot open the checkpoint");
  auto fail = [&](const std::string& why) { throw Error(path + ": " + why); };
  char magic[sizeof kMagic];
  if (!is.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    fail("not an erythro CGMD checkpoint");
  int64_t rows = 0, size = 0;
  GearState s;
  if (!is.read(reinterpret_cast<char*>(&rows), sizeof rows) ||
      !is.read(reinterpret_cast<char*>(&s.step), sizeof s.step) ||
      !is.read(reinterpret_cast<char*>(&s.dt_ns), sizeof s.dt_ns))
    fail("truncated checkpoint");
  if (rows != dimension)
    fail("the checkpoint has " + std::to_string(rows / 3) + " junctions, the network " +
         std::to_string(dimension / 3));
  if (s.step < 0 || !(s.dt_ns > 0)) fail("corrupt checkpoint header");
  s.r.resize(rows, 6);
  if (!is.read(reinterpret_cast<char*>(s.r.data()),
               static_cast<std::streamsize>(sizeof(double) * s.r.size())) ||
      !is.read(reinterpret_cast<char*>(&size), sizeof size) || size < 0 || size > (1LL << 32))
    fail("truncated checkpoint");
  std::string t(static_cast<size_t>(size), '\0');
  if (!is.read(t.data(), size)) fail("truncated checkpoint");
  if (!s.r.allFinite()) fail("the checkpoint holds non-finite values");
  if (text) *text = std::move(t);
  return s;
}

Report damped_cgmd(const Problem& problem, Eigen::VectorXd& x, const DampedCgmdOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto since = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  Report r;
  r.solver = "cgmd";
  Eigen::VectorXd g;
  double e = problem.value(x, &g);
  ++r.evaluations;
  auto finish = [&](StopReason why, const std::string& message) {
    return finish_run(r, why, message, e, g, since());
  };
  if (!std::isfinite(e))
    return finish(StopReason::infeasible_start,
                  "the start is outside the energy's domain: " + problem.describe_infeasibility(x));
  CgmdSettings s;
  s.mass_Da = o.mass_Da;
  s.temperature_K = 0;
  s.initial_temperature_K = 0;
  s.thermostat_steps = o.thermostat_steps;
  s.dt_ns = o.dt_ns;
  s.omega_dt = o.omega_dt;
  Cgmd md(problem, x, s);
  ++r.evaluations;  // the start's forces
  const Tolerances& tol = o.tolerances;
  const int every = std::max(1, o.check_every);
  double e_window = e;
  for (;;) {
    const Residual res = residual(g);
    if (auto stop = first_order_stop(tol, res, r.iterations, since()))
      return finish(stop->why, stop->message);
    if (o.progress && r.iterations % o.progress_every < every)
      o.progress({r.iterations, e, res.rms, res.max, md.dt_ns(), since(), "", 0, 0, 0});
    for (int i = 0; i < every; ++i) {
      if (!md.step()) {
        x = md.positions();
        e = problem.value(x, &g);
        ++r.evaluations;
        return finish(StopReason::solver_failure, "the damped run failed: " + md.failure());
      }
      ++r.iterations;
      ++r.evaluations;
    }
    x = md.positions();
    e = problem.value(x, &g);
    ++r.evaluations;
    if (tol.energy_rel > 0 && r.iterations % (10 * every) == 0) {
      if (std::abs(e_window - e) <= tol.energy_rel * std::abs(e))
        return finish(StopReason::energy_change,
                      "converged: relative energy change over 10 checks below tolerance");
      e_window = e;
    }
  }
}

}  // namespace erythro::minimizers
