#pragma once
// The fictitious two-dimensional liquids of the paper's network generator ("Cytoskeleton
// structure generation"): particles constrained to a closed surface, interacting by a
// Lennard-Jones (degree-6 networks) or Stillinger-Weber (degree-4 and degree-3 networks)
// potential, moved by constrained Langevin dynamics and quenched to their inherent structure.
//
// Units: positions in nm; energies in the liquid's own unit epsilon (the liquids are fictitious:
// only their structure is used, never their energy); mass 1, so the time unit is
// tau = sigma sqrt(m / epsilon) and temperatures are kB T / epsilon.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "mesh/closest_point.hpp"
#include "mesh/generators.hpp"
#include "mesh/surface.hpp"

namespace erythro::mesh {

// A closed surface the particles are held on.
class ParticleSurface {
 public:
  virtual ~ParticleSurface() = default;
  // Moves p onto the surface (to the nearest point, or close to it) and returns the unit outward
  // normal there. `hint` carries a surface's own memory of where p was (a triangle of a mesh)
  // from one call to the next for the same particle; -1 if none.
  virtual Eigen::Vector3d project(Eigen::Vector3d& p, int& hint) const = 0;
  Eigen::Vector3d project(Eigen::Vector3d& p) const {
    int none = -1;
    return project(p, none);
  }
  // Whether every ray from the origin crosses the surface once, so that the Delaunay
  // triangulation of the radial projection is a valid network topology.
  virtual bool star_shaped() const = 0;
  virtual std::string describe() const = 0;
};

// Eq. 14 as the implicit surface g(x) = y^2 - R^2 (1 - s) P(s)^2 = 0, s = (x^2 + z^2) / R^2,
// P(s) = c0 + c1 s + c2 s^2: smooth everywhere, including the rim (y = 0, where the explicit
// form y(s) has an infinite slope) and the poles, and its gradient never vanishes while P > 0
// on [0, 1] (true along the whole sphere -> biconcave morph). Projection: Newton steps along
// grad g.
class Eq14ParticleSurface final : public ParticleSurface {
 public:
  explicit Eq14ParticleSurface(const Eq14Surface& s);
  using ParticleSurface::project;
  Eigen::Vector3d project(Eigen::Vector3d& p, int& hint) const override;
  bool star_shaped() const override { return true; }
  std::string describe() const override;
  const Eq14Surface& shape() const { return s_; }

 private:
  Eq14Surface s_;
};

// Any closed triangulated shape (e.g. a deflated cell from erythro deflate): the nearest point
// of the mesh (CGAL AABB tree) and the outward normal of the triangle it lies on. Not
// star-shaped in general (a cup is not), so networks on it are kept Delaunay by flips only.
class TriangleMeshParticleSurface final : public ParticleSurface {
 public:
  explicit TriangleMeshParticleSurface(const Surface& shape)
      : mesh_(shape), vertices_(shape.x.cols()) {}
  using ParticleSurface::project;
  Eigen::Vector3d project(Eigen::Vector3d& p, int& hint) const override {
    const TriangleMeshSurface::Hit hit = mesh_.closest(p, hint);
    p = hit.point;
    hint = hit.triangle;
    return hit.normal;
  }
  bool star_shaped() const override { return false; }
  std::string describe() const override {
    return "triangulated shape (" + std::to_string(vertices_) + " vertices)";
  }

 private:
  TriangleMeshSurface mesh_;
  long vertices_;
};

enum class LiquidKind { lennard_jones, stillinger_weber };
std::string to_string(LiquidKind kind);
LiquidKind liquid_kind_from_string(const std::string& name);  // "lj" / "sw" or the full names

struct LiquidPotential {
  LiquidKind kind = LiquidKind::lennard_jones;
  double sigma_nm = 75.0 / 1.11145;
  // Lennard-Jones 4[(sigma/r)^12 - (sigma/r)^6], shifted so that energy and force vanish at the
  // cutoff (smooth forces for the quench).
  double lj_cutoff = 2.5;  // in sigma
  // Stillinger-Weber (Stillinger & Weber 1985): pair A (B (sigma/r)^p - (sigma/r)^q)
  // exp(1 / (r/sigma - a)) and triplet lambda exp(gamma / (r_ij/sigma - a) + gamma /
  // (r_ik/sigma - a)) (cos theta_jik - cos theta0)^2 about every particle i. Silicon's values
  // except lambda and theta0, which set the preferred coordination.
  double sw_A = 7.049556277, sw_B = 0.6022245584, sw_p = 4, sw_q = 0, sw_a = 1.8;
  double sw_lambda = 21, sw_gamma = 1.2, sw_theta0_deg = 109.4712206;

  double cutoff_nm() const;
  // The paper's LJ choice: sigma such that the zero-temperature triangular lattice constant of
  // this (cut and shifted) potential equals `lattice_constant_nm` (paper: L0 = 75 nm; 1.11145
  // sigma without cutoff).
  static LiquidPotential lennard_jones(double lattice_constant_nm, double cutoff_sigma = 2.5);
};

// Triangular lattice constant / sigma at zero temperature and pressure for the shifted LJ with
// the given cutoff (in sigma): the minimum of the lattice energy per particle, by lattice sums.
double lj_triangular_lattice_constant(double cutoff_sigma);

// Energy (epsilon) and forces (epsilon/nm, the negative gradient) of the liquid at x, by brute
// force over all pairs and triplets: the reference the neighbour-list code is tested against.
double liquid_energy_reference(const LiquidPotential& potential, const Points& x, Points* forces);

struct LangevinSettings {
  double dt = 0.005;      // tau
  double friction = 1.0;  // 1/tau
  double kT = 0.5;        // epsilon
};

struct QuenchReport;
struct QuenchSettings {
  // The largest tangential force at the end (epsilon/sigma): 1e-4 places every particle within
  // ~1e-4 nm of its minimum (the LJ bond stiffness is ~57 epsilon/sigma^2), far below anything
  // the network or its statistics can see.
  double force_tolerance = 1e-4;
  // Or the energy stalls: relative change below this over 1,000 steps. On a triangulated shape
  // (piecewise flat) a particle on a ridge keeps a force across it, so only the energy settles.
  double energy_tolerance = 1e-10;
  long max_steps = 200000;
  double dt = 0.005, dt_max = 0.05;  // tau (FIRE)
  // Called every `progress_every` steps with the state so far (long quenches say how they go).
  std::function<void(const QuenchReport&)> progress;
  long progress_every = 2000;
};

struct QuenchReport {
  bool converged = false;
  bool by_energy = false;  // converged on the energy criterion, not the force
  long steps = 0;
  double max_force = 0;  // epsilon/sigma
  double energy = 0;     // epsilon
};

// Particles of a liquid on a surface. Pair (and triplet) searches use a Verlet list of radius
// cutoff + skin, rebuilt when a particle has moved more than skin/2 since the last build.
class Liquid {
 public:
  Liquid(Points x, const LiquidPotential& potential, uint64_t seed);

  int size() const { return static_cast<int>(x_.cols()); }
  const Points& positions() const { return x_; }
  const LiquidPotential& potential() const { return potential_; }
  // Potential energy (epsilon) at the current positions.
  double energy() const { return energy_; }
  // Tangential forces (epsilon/nm) at the current positions: the normal part is the constraint's.
  const Points& forces() const { return f_; }

  // Projects every particle onto `surface` (e.g. after the surface changed) and draws
  // velocities from the Maxwell-Boltzmann distribution at kT, tangent to the surface.
  void place_on(const ParticleSurface& surface, double kT);
  // One BAOAB Langevin step (Leimkuhler & Matthews): half kick, half drift, friction and noise,
  // half drift, forces, half kick; positions projected onto the surface after each drift and
  // velocities onto its tangent planes (RATTLE-like), so the particles never leave it.
  void step(const ParticleSurface& surface, const LangevinSettings& settings);
  // Kinetic temperature (epsilon): twice the kinetic energy per tangential degree of freedom.
  double temperature() const;
  // Minimizes the energy on the surface (FIRE, Bitzek et al. 2006, with the same projections):
  // the liquid's inherent structure (Stillinger 1999).
  QuenchReport quench(const ParticleSurface& surface, const QuenchSettings& settings);
  // Largest tangential force, epsilon/sigma.
  double max_force() const;
  long neighbour_list_builds() const { return builds_; }

 private:
  void compute_forces();
  void build_neighbours();
  void ensure_neighbours();
  void drift(const ParticleSurface& surface, double dt);

  LiquidPotential potential_;
  Points x_, v_, f_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<int> hints_;  // per particle, for ParticleSurface::project
  double energy_ = 0;
  double skin_nm_;
  Points x_at_build_;
  std::vector<int> start_, neighbours_;  // CSR full lists within cutoff + skin
  std::vector<Points> chunk_f_;          // per-chunk force buffers (compute_forces)
  long builds_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace erythro::mesh
