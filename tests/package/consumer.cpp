// Relaxes the paper's network construction on a small sphere through the installed library:
// exit 0 only if the end state is a verified minimum with a small residual, as the program's
// relax would report it.
#include <cstdio>
#include <erythro/studies/network.hpp>
#include <erythro/studies/parameter_settings.hpp>
#include <erythro/studies/relax.hpp>

int main() {
  using namespace erythro;
  const mesh::Surface s = studies::sphere_network(3, 600);
  core::Parameters p = studies::resolve_parameters({}, {{"k_bend", 300.0}, {"theta0", 0.0}});
  p = p.coarse_grained(studies::mean_link_length(s));
  mesh::Points x = s.x;
  for (int i = 0; i < x.cols(); ++i) x.col(i).x() *= 1.05;  // away from the reference
  const core::Energy energy(s.topology, p, s.x);
  studies::RelaxSettings settings;
  const minimizers::Report r = studies::relax(energy, x, settings);
  std::printf(
      "%d vertices: %s after %d iterations, residual %.3g pN, lowest eigenvalue %.3g pN/nm\n",
      static_cast<int>(x.cols()), minimizers::to_string(r.minimum), r.iterations, r.residual_rms_pN,
      r.lowest_eigenvalue);
  return minimizers::converged(r) && r.minimum == minimizers::Minimum::verified ? 0 : 1;
}
