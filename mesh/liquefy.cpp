#include "mesh/liquefy.hpp"

#include <algorithm>
#include <cmath>

#include "base/error.hpp"

namespace erythro::mesh {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Mean-squared displacement in units of a0^2. On a star-shaped surface that is changing size
// (the shrinking sphere, the morph) the displacement is measured between directions, scaled by
// the current mean radius, so that the surface's own motion does not count as diffusion.
double msd(const Points& x, const Points& x0, bool star_shaped, double a0) {
  const int n = static_cast<int>(x.cols());
  double sum = 0;
  if (star_shaped) {
    const double r = x.colwise().norm().mean();
    for (int i = 0; i < n; ++i)
      sum += r * r * (x.col(i).normalized() - x0.col(i).normalized()).squaredNorm();
  } else {
    sum = (x - x0).colwise().squaredNorm().sum();
  }
  return sum / n / (a0 * a0);
}

// Keeps the triangulation of the particles Delaunay as they move.
class Topologist {
 public:
  Topologist(const Surface& start, bool star_shaped, FlipCriterion criterion)
      : mesh_(start.topology), star_shaped_(star_shaped), criterion_(criterion) {}

  void update(const Points& x, const ParticleSurface& surface) {
    flips_ += mesh_.flip_to_delaunay(x, criterion_);
    // Lawson flips cannot untangle a triangulation that particles have crossed; on a star-shaped
    // surface build it anew (CGAL), elsewhere that means the run moved particles too far.
    const auto outward = [&](const Eigen::Vector3d& p) {
      Eigen::Vector3d q = p;
      return surface.project(q);
    };
    if (mesh_.count_folded(x, outward) == 0) return;
    if (!star_shaped_)
      throw Error(
          "liquefied network: particles crossed each other's links between flip passes on " +
          surface.describe() + "; lower flip_every or the time step");
    mesh_ = FlipMesh(triangulate_star_shaped(x, "liquefied network").topology);
    ++rebuilds_;
    if (criterion_ != FlipCriterion::projected_sphere)
      flips_ += mesh_.flip_to_delaunay(x, criterion_);
  }
  double degree6_percent() const {
    const std::vector<int> d = mesh_.degrees();
    return 100.0 * std::count(d.begin(), d.end(), 6) / static_cast<double>(d.size());
  }
  Topology topology() const { return mesh_.topology("liquefied network"); }
  long flips() const { return flips_; }
  int rebuilds() const { return rebuilds_; }

 private:
  FlipMesh mesh_;
  bool star_shaped_;
  FlipCriterion criterion_;
  long flips_ = 0;
  int rebuilds_ = 0;
};

}  // namespace

LiquefyResult liquefy(const Surface& start, const LiquidPotential& potential,
                      const LiquefySchedule& sched, uint64_t seed,
                      const LiquefyProgress& progress) {
  if (!sched.surface) throw Error("liquefy: no surface schedule");
  if (sched.stage_steps < 8) throw Error("liquefy: stage_steps must be at least 8");
  if (sched.flip_every < 1) throw Error("liquefy: flip_every must be at least 1");
  if (!(sched.kT_start > 0) || !(sched.kT_step >= 0) || !(sched.kT_max >= sched.kT_start))
    throw Error("liquefy: need 0 < kT_start <= kT_max and kT_step >= 0");
  const auto t0 = std::chrono::steady_clock::now();
  LiquefyResult result;
  long step = 0;
  auto surface_at = [&](long s) {
    const double progress = sched.transform_steps > 0
                                ? std::min(1.0, static_cast<double>(s) / sched.transform_steps)
                                : 1.0;
    return sched.surface(progress);
  };
  std::shared_ptr<const ParticleSurface> surface = surface_at(0);
  const bool star = surface->star_shaped();
  if (sched.criterion == FlipCriterion::projected_sphere && !star)
    throw Error(
        "liquefy: the projected-sphere Delaunay criterion needs a star-shaped surface, not " +
        surface->describe());
  Topologist topologist(start, star, sched.criterion);
  Liquid liquid(start.x, potential, seed);
  double kT = sched.kT_start;
  liquid.place_on(*surface, kT);

  // Runs `count` steps at kT; returns the MSD (a0^2) at count/4 and at the end.
  auto run = [&](long count, std::array<double, 2>& m) {
    LangevinSettings dyn = sched.dynamics;
    dyn.kT = kT;
    const Points x0 = liquid.positions();
    for (long i = 0; i < count; ++i) {
      if (sched.transform_steps > 0 && step <= sched.transform_steps) surface = surface_at(step);
      liquid.step(*surface, dyn);
      ++step;
      if (step % sched.flip_every == 0) topologist.update(liquid.positions(), *surface);
      if (i + 1 == count / 4) m[0] = msd(liquid.positions(), x0, star, sched.lattice_constant_nm);
    }
    m[1] = msd(liquid.positions(), x0, star, sched.lattice_constant_nm);
  };
  auto record = [&](const std::string& phase, const std::array<double, 2>& m) {
    LiquefyStage st;
    st.phase = phase;
    st.step = step;
    st.kT = kT;
    st.temperature = liquid.temperature();
    st.energy_per_particle = liquid.energy() / liquid.size();
    st.msd_a0sq = m[1];
    st.msd_slope = m[0] > 0 ? std::log(m[1] / m[0]) / std::log(4.0) : 0;
    st.degree6_percent = topologist.degree6_percent();
    st.flips = topologist.flips();
    st.wall_s = seconds_since(t0);
    result.stages.push_back(st);
    if (progress) progress(st);
    return st;
  };

  // Heating: raise kT stage by stage until self-diffusion sets in.
  std::array<double, 2> m{0, 0};
  if (sched.detect_melting) {
    for (;;) {
      run(sched.stage_steps, m);
      const LiquefyStage st = record("heat", m);
      // Only a liquid on the final surface counts: while the sphere still shrinks, the sparse
      // start rearranges (and cavitates) at any temperature, which is not melting.
      const bool final_shape = step >= sched.transform_steps;
      if (final_shape && st.msd_slope >= sched.melt_slope && st.msd_a0sq >= sched.melt_msd_a0sq)
        break;
      kT += sched.kT_step;
      if (kT > sched.kT_max + 1e-12)
        throw Error("liquefy: the " + to_string(potential.kind) +
                    " liquid did not melt up to kT = " + std::to_string(sched.kT_max) +
                    " (raise heating.kT_max or stage_steps)");
    }
  }
  result.kT_melt = kT;
  kT *= sched.hold_factor;
  result.kT_hold = kT;
  // Equilibration above the melting point, in blocks of stage_steps, until the surface has its
  // final shape and equilibrate_steps have passed.
  long held = 0;
  while (held < sched.equilibrate_steps || step < sched.transform_steps) {
    const long block = std::min(
        sched.stage_steps, std::max(sched.equilibrate_steps - held, sched.transform_steps - step));
    run(std::max<long>(block, 8), m);
    held += std::max<long>(block, 8);
    record("equilibrate", m);
  }
  surface = surface_at(sched.transform_steps);
  result.thermal = liquid.positions();

  // Quench to the inherent structure, then the final flips.
  mesh::QuenchSettings qs = sched.quench;
  if (progress)
    qs.progress = [&](const QuenchReport& r) {
      LiquefyStage st;
      st.phase = "quench";
      st.step = step + r.steps;
      st.energy_per_particle = r.energy / liquid.size();
      st.max_force = r.max_force;
      st.wall_s = seconds_since(t0);
      progress(st);
    };
  result.quench = liquid.quench(*surface, qs);
  if (!result.quench.converged)
    throw Error("liquefy: the quench stopped after " + std::to_string(result.quench.steps) +
                " steps with a largest force of " + std::to_string(result.quench.max_force) +
                " epsilon/sigma (tolerance " + std::to_string(sched.quench.force_tolerance) + ")");
  topologist.update(liquid.positions(), *surface);
  result.network.x = liquid.positions();
  result.network.topology = topologist.topology();
  validate_geometry(result.network.topology, result.network.x, "liquefied network");
  result.steps = step;
  result.flips = topologist.flips();
  result.retriangulations = topologist.rebuilds();
  result.wall_s = seconds_since(t0);
  return result;
}

}  // namespace erythro::mesh
