#pragma once
// Element kernels of Eq. 1: one small function per term, from the same expressions for value,
// gradient and second derivative. The Energy (core/energy.cpp) sums them over the network and
// Energy::hessian (core/hessian.cpp) assembles their second derivatives by the chain rule; no
// formula of the paper is written anywhere else, so a new term is one kernel here plus its
// entry in the Energy. Tests (tests/core/test_kernels.cpp) check each against finite
// differences and closed forms. Gradients are dF/dx (the force on a vertex is minus the
// gradient). The terms, in the order of this file: links (Eq. 9; other laws in
// core/link_laws.hpp), plaquettes (Eq. 7), the surface and volume constraints (Eqs. 2-3),
// bending (Eqs. 4-5, and the weights of Eq. 15) and the dead loads of the optical tweezers.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "core/vec3.hpp"

namespace erythro::core::kernels {

using core::Vec3;

// Worm-like-chain spectrin link, Eq. 9: V(L) = kBT Lmax/(4p) (3x^2 - 2x^3)/(1 - x), x = L/Lmax.
// Its derivative is minus the Marko-Siggia force of Eq. 8:
//   dV/dL = kBT/p [1/(4(1-x)^2) - 1/4 + x],   d2V/dL2 = kBT/(p Lmax) [1/(2(1-x)^3) + 1].
// The other link laws (core/link_laws.hpp) share its interface: eval() gives V, dV/dL and
// optionally d2V/dL2 from one set of expressions on [0, max_length()), and the law's two
// rescalings (force axis, extension axis) return a law of the same kind.
// A link law's coefficients, in the order its struct lists them (unused entries 0), with
// tension_gradient(L) and energy_gradient(L), the tension's and the energy's derivatives with
// respect to them at fixed L: the links' part of the parameter derivatives
// (core/parameter_derivatives.cpp), which chains them with how the parameters set the
// coefficients (make_link_law).
using Coefficients = std::array<double, 5>;

struct Wlc {
  double kBT_over_p;  // pN
  double lmax;        // nm
  // V and dV/dL at x = L/Lmax in [0, 1), given r = 1/(1 - x) (the hot loop shares that
  // division with 1/L).
  double at(double x, double r, double& tension) const {
    tension = kBT_over_p * (0.25 * r * r - 0.25 + x);
    return 0.25 * kBT_over_p * lmax * x * x * (3.0 - 2.0 * x) * r;
  }
  double at(double x, double& tension) const { return at(x, 1.0 / (1.0 - x), tension); }
  // V(L), dV/dL and, if asked, d2V/dL2, for 0 <= L < Lmax.
  double eval(double L, double& tension, double* stiffness = nullptr) const {
    const double x = L / lmax, omx = 1.0 - x;
    if (stiffness) *stiffness = kBT_over_p / lmax * (0.5 / (omx * omx * omx) + 1.0);
    return at(x, 1.0 / omx, tension);
  }
  double max_length() const { return lmax; }
  double energy(double L) const {
    double t;
    return at(L / lmax, t);
  }
  double tension(double L) const {  // dV/dL
    double t;
    at(L / lmax, t);
    return t;
  }
  double stiffness(double L) const {  // d2V/dL2
    double t, s;
    eval(L, t, &s);
    return s;
  }
  Coefficients coefficients() const { return {kBT_over_p, lmax}; }
  // df/d(kBT/p) = f / (kBT/p); f depends on L/Lmax only, so df/dLmax = -V''(L) L / Lmax.
  Coefficients tension_gradient(double L) const {
    const double x = L / lmax, omx = 1.0 - x, r = 1.0 / omx;
    return {0.25 * r * r - 0.25 + x, -kBT_over_p / lmax * (0.5 * r * r * r + 1.0) * x};
  }
  // dV/dc: V = (kBT/p) Lmax phi(L/Lmax), so dV/d(kBT/p) = V/(kBT/p) and dV/dLmax = (V - f L)/Lmax.
  Coefficients energy_gradient(double L) const {
    double f1;
    const double V1 = Wlc{1.0, lmax}.eval(L, f1);  // per unit kBT/p (which may be 0)
    return {V1, kBT_over_p * (V1 - f1 * L) / lmax};
  }
  // a f(L): V is linear in kBT/p.
  Wlc force_scaled(double a) const { return {a * kBT_over_p, lmax}; }
  // f(L/s), V -> s V(L/s): the same chain with contour length s Lmax.
  Wlc extension_scaled(double s) const { return {kBT_over_p, s * lmax}; }
};

// Link element: value and gradient with respect to xa (the gradient at xb is its negative), for
// any link law. Returns false outside the law's domain (L >= max_length()), where the energy is
// +infinity.
template <class Law>
inline bool link(const Law& w, const Vec3& xa, const Vec3& xb, double& value, Vec3& grad_a) {
  const Vec3 d = xa - xb;
  const double L = d.norm();
  if (!(L < w.max_length())) return false;
  double tension;
  value = w.eval(L, tension);
  grad_a = L > 0 ? (tension / L) * d : Vec3::Zero();
  return true;
}

// Right-hand normal of a counter-clockwise triangle, |N| = 2 A (points out of the cell).
inline Vec3 area_normal(const Vec3& x0, const Vec3& x1, const Vec3& x2) {
  return (x1 - x0).cross(x2 - x0);
}

// dA/dx_k = 1/2 n x (x_{k+2} - x_{k+1}), n = N/|N|: the in-plane push away from the opposite
// edge, of length half that edge.
inline Vec3 area_gradient(const Vec3& n_unit, const Vec3& x_next, const Vec3& x_prev) {
  return 0.5 * n_unit.cross(x_prev - x_next);
}

// Plaquette term of Eq. 7, C_q / A^q, as a function of the area, and dE/dA = -q C_q / A^(q+1)
// from the inverse area (no division: the Energy caches 1/|N| = 1/(2A)).
inline double plaquette_energy(double C, double q, double A) {
  return q == 1.0 ? C / A : C * std::pow(A, -q);
}
inline double plaquette_dE_dA(double C, double q, double inv_A) {
  return q == 1.0 ? -C * inv_A * inv_A : -q * C * std::pow(inv_A, q + 1.0);
}
// d2E/dA2 = q (q + 1) C_q / A^(q+2), positive: the plaquette term is convex in its area.
inline double plaquette_d2E_dA2(double C, double q, double inv_A) {
  return q * (q + 1.0) * C * std::pow(inv_A, q + 2.0);
}

// Enclosed-volume element (divergence theorem): Omega_alpha = (x_alpha . n_alpha) A_alpha / 3
// = x0 . (x1 x x2) / 6. On a closed surface the fan of triangles around each vertex turns the
// element gradients (x_{k+1} x x_{k+2})/6 into N_alpha/6 per vertex: the x_k x (...) parts
// telescope to zero around the fan. erythro uses the N/6 form: it needs no cross product and does
// not depend on where the origin is.
inline double volume_element(const Vec3& x0, const Vec3& x1, const Vec3& x2) {
  return x0.dot(x1.cross(x2)) * (1.0 / 6.0);
}

// Surface and volume constraints, Eqs. 3 and 2, as functions of the cell's total Q (the area
// A_total = sum A_alpha, n = 2, or the volume Omega_total = sum Omega_alpha, n = 3):
//   F = k (Q - Q_d)^2 kBT / (2 L0^n Q_d),  dF/dQ = k kBT (Q - Q_d) / (L0^n Q_d),
//   d2F/dQ2 = k kBT / (L0^n Q_d).
// L0 is the global parameter whatever the reference. F depends on the positions only through Q,
// so its gradient is dF/dQ times the element gradients (dA_alpha/dx, N_alpha/6) and its Hessian
// dF/dQ d2Q + d2F/dQ2 dQ dQ^T: the element part local, the rank-one part dense (core/hessian.hpp).
struct TotalConstraint {
  double k_kBT;        // k kBT, pN nm (with the term's scale)
  double denominator;  // L0^n Q_d
  double desired;      // Q_d
  double energy(double Q) const {
    return k_kBT * (Q - desired) * (Q - desired) / (2 * denominator);
  }
  double dF_dQ(double Q) const { return k_kBT * (Q - desired) / denominator; }
  double d2F_dQ2() const { return k_kBT / denominator; }
};
// Eq. 3: k = k_surface (times its scale), Q_d = A_d in nm^2.
inline TotalConstraint surface_constraint(double k, double kBT, double L0, double A_desired) {
  return {k * kBT, L0 * L0 * A_desired, A_desired};
}
// Eq. 2: k = k_volume (times its scale), Q_d = Omega_d in nm^3.
inline TotalConstraint volume_constraint(double k, double kBT, double L0, double V_desired) {
  return {k * kBT, L0 * L0 * L0 * V_desired, V_desired};
}

// ---- Second derivatives, for the Newton solver (3x3 blocks). ----

using Mat3 = Eigen::Matrix3d;

// [v]_x, the matrix of v x (.).
inline Mat3 cross_matrix(const Vec3& v) {
  Mat3 m;
  m << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
  return m;
}

// Link element: d2V/dxa2 = V'' u u^T + (V'/L)(I - u u^T), u = (xa - xb)/L; the blocks at (b, b)
// are the same and those at (a, b), (b, a) their negative. Requires 0 < L.
inline Mat3 link_hessian(double tension, double stiffness, const Vec3& xa, const Vec3& xb) {
  const Eigen::Vector3d d = Eigen::Vector3d(xa - xb);
  const double L = d.norm();
  const Eigen::Vector3d u = d / L;
  const Mat3 uu = u * u.transpose();
  return stiffness * uu + (tension / L) * (Mat3::Identity() - uu);
}
// The same for a link law, at 0 < L < max_length().
template <class Law>
inline Mat3 link_hessian(const Law& w, const Vec3& xa, const Vec3& xb) {
  double tension, stiffness;
  w.eval((xa - xb).norm(), tension, &stiffness);
  return link_hessian(tension, stiffness, xa, xb);
}

// Second derivatives of the area A of the counter-clockwise triangle (x0, x1, x2): block [k][j]
// is d2A/dx_k dx_j. With N = (x1 - x0) x (x2 - x0) = 2A n, the opposite edges
// e_k = x_{k+2} - x_{k+1} and dN/dx_k = [e_k]_x, the gradient is g_k = -(e_k x N)/(4A), so
//   d2A/dx_k dx_j = -(-[N]_x de_k/dx_j + [e_k]_x [e_j]_x)/(4A) - g_k g_j^T / A,
// with de_k/dx_j = I for j = k+2, -I for j = k+1 and 0 for j = k.
inline std::array<std::array<Mat3, 3>, 3> area_hessian(const Vec3& x0, const Vec3& x1,
                                                       const Vec3& x2) {
  const Vec3 x[3] = {x0, x1, x2};
  const Vec3 N = area_normal(x0, x1, x2);
  const double A = 0.5 * N.norm();
  Vec3 e[3];
  Eigen::Vector3d g[3];
  for (int k = 0; k < 3; ++k) {
    e[k] = x[(k + 2) % 3] - x[(k + 1) % 3];
    g[k] = Eigen::Vector3d(-(1.0 / (4.0 * A)) * e[k].cross(N));
  }
  const Mat3 Nx = cross_matrix(N);
  std::array<std::array<Mat3, 3>, 3> H;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) {
      const double de = j == (k + 2) % 3 ? 1.0 : j == (k + 1) % 3 ? -1.0 : 0.0;
      H[k][j] = -(-de * Nx + cross_matrix(e[k]) * cross_matrix(e[j])) / (4.0 * A) -
                g[k] * g[j].transpose() / A;
    }
  return H;
}

// Second derivatives of the volume element x0 . (x1 x x2)/6: zero diagonal blocks, and
// d2/dx_k dx_{k+1} = -[x_{k+2}]_x / 6, d2/dx_k dx_{k+2} = [x_{k+1}]_x / 6.
inline std::array<std::array<Mat3, 3>, 3> volume_element_hessian(const Vec3& x0, const Vec3& x1,
                                                                 const Vec3& x2) {
  const Vec3 x[3] = {x0, x1, x2};
  std::array<std::array<Mat3, 3>, 3> H;
  for (int k = 0; k < 3; ++k) {
    H[k][k] = Mat3::Zero();
    H[k][(k + 1) % 3] = -cross_matrix(x[(k + 2) % 3]) / 6.0;
    H[k][(k + 2) % 3] = cross_matrix(x[(k + 1) % 3]) / 6.0;
  }
  return H;
}

// Hinge (pair of plaquettes sharing link a->b): alpha = (a,b,c), beta = (b,a,d), both
// counter-clockwise seen from outside, with area normals Na = (xb-xa)x(xc-xa) and
// Nb = (xa-xb)x(xd-xb). The dihedral angle theta between the unit normals is signed by the
// paper's Eq. 5 rule: positive where the surface is convex, i.e. where
// (n_alpha - n_beta) . (x_alpha - x_beta) >= 0. With e = xb - xa that sign equals the sign of
// (n_alpha x n_beta) . e, which is smooth, so
//   cos theta = n_alpha . n_beta,   sin theta = (n_alpha x n_beta) . e / |e|
// give theta without atan2 or a branch, and stay accurate near 0 and pi.
struct HingeAngle {
  double cos_theta, sin_theta;
  // d theta/dx in factored form (the Energy scales the scalars before touching vectors):
  //   d/dxc = coef_c Na,  d/dxd = coef_d Nb,
  //   d/dxa = (proj_c - 1) d/dxc + (proj_d - 1) d/dxd,  d/dxb = -proj_c d/dxc - proj_d d/dxd.
  double coef_c, coef_d, proj_c, proj_d;
};

// The angle and its gradient from the link vector e = xb - xa (length el, inverse inv_el), the
// apexes relative to a (uc = xc - xa, ud = xd - xa) and the area normals with their inverse
// lengths (the Energy caches them per plaquette).
inline HingeAngle hinge_angle(const Vec3& e, double el, double inv_el, const Vec3& uc,
                              const Vec3& ud, const Vec3& Na, double inv_na, const Vec3& Nb,
                              double inv_nb) {
  HingeAngle h;
  const double inv_ab = inv_na * inv_nb;
  const auto d = dot4(Na, Nb, Na.cross(Nb), e, uc, e, ud, e);
  h.cos_theta = d[0] * inv_ab;
  h.sin_theta = d[1] * (inv_ab * inv_el);
  // Moving c along n_alpha by delta turns alpha about the link by delta/h_c (h_c = |Na|/|e|
  // the height of c), flattening a convex hinge: d theta/d xc = -|e| Na/|Na|^2; likewise d.
  h.coef_c = -el * inv_na * inv_na;
  h.coef_d = -el * inv_nb * inv_nb;
  // The link's ends share the rotation in proportion to the projections of c and d on the link
  // (Bridson et al. 2003); the four gradients sum to zero (translation invariance).
  const double inv_e2 = inv_el * inv_el;
  h.proj_c = d[2] * inv_e2;
  h.proj_d = d[3] * inv_e2;
  return h;
}

inline HingeAngle hinge_angle(const Vec3& xa, const Vec3& xb, const Vec3& xc, const Vec3& xd,
                              const Vec3& Na, const Vec3& Nb) {
  const Vec3 e = xb - xa;
  const double el = e.norm();
  return hinge_angle(e, el, 1.0 / el, xc - xa, xd - xa, Na, 1.0 / Na.norm(), Nb, 1.0 / Nb.norm());
}

// The four vectors d theta/dx_{a,b,c,d} of a HingeAngle.
struct HingeGradient {
  Vec3 a, b, c, d;
};
inline HingeGradient hinge_gradient(const HingeAngle& h, const Vec3& Na, const Vec3& Nb) {
  const Vec3 gc = h.coef_c * Na, gd = h.coef_d * Nb;
  return {(h.proj_c - 1.0) * gc + (h.proj_d - 1.0) * gd, -h.proj_c * gc - h.proj_d * gd, gc, gd};
}

// Second derivatives of the signed dihedral angle of the hinge (a, b, c, d): the 12x12 matrix
// d2 theta / dx_i dx_j, vertices in the order a, b, c, d. With e = xb - xa, u_c = xc - xa,
// u_d = xd - xa, the normals are Na = e x u_c and Nb = u_d x e; the gradient of hinge_gradient,
//   g_c = -|e| Na/|Na|^2, g_d = -|e| Nb/|Nb|^2, p_c = u_c.e/|e|^2, p_d = u_d.e/|e|^2,
//   g_a = (p_c - 1) g_c + (p_d - 1) g_d, g_b = -p_c g_c - p_d g_d,
// is differentiated with respect to (e, u_c, u_d) by the product rule and mapped to the
// vertices (xa moves e, u_c and u_d by -1; xb, xc, xd each move one of them by +1).
inline Eigen::Matrix<double, 12, 12> hinge_angle_hessian(const Vec3& xa, const Vec3& xb,
                                                         const Vec3& xc, const Vec3& xd) {
  using V3 = Eigen::Vector3d;
  using R3 = Eigen::RowVector3d;
  const V3 e = V3(xb - xa), uc = V3(xc - xa), ud = V3(xd - xa);
  const V3 Na = e.cross(uc), Nb = ud.cross(e);
  const double l = e.norm(), l2 = l * l, na = Na.squaredNorm(), nb = Nb.squaredNorm();
  const V3 gc = -l / na * Na, gd = -l / nb * Nb;
  const double pc = uc.dot(e) / l2, pd = ud.dot(e) / l2;
  enum { E, UC, UD };
  // d(Na)/dw, d(Nb)/dw for w = e, u_c, u_d.
  const Mat3 Z = Mat3::Zero();
  const Mat3 dNa[3] = {-cross_matrix(Vec3(uc)), cross_matrix(Vec3(e)), Z};
  const Mat3 dNb[3] = {cross_matrix(Vec3(ud)), Z, -cross_matrix(Vec3(e))};
  const R3 dl[3] = {e.transpose() / l, R3::Zero(), R3::Zero()};
  const R3 dpc[3] = {uc.transpose() / l2 - 2 * uc.dot(e) / (l2 * l2) * e.transpose(),
                     e.transpose() / l2, R3::Zero()};
  const R3 dpd[3] = {ud.transpose() / l2 - 2 * ud.dot(e) / (l2 * l2) * e.transpose(), R3::Zero(),
                     e.transpose() / l2};
  Mat3 dg[4][3];  // d g_v / d w, v = a, b, c, d
  for (int w = 0; w < 3; ++w) {
    const R3 dna = 2 * Na.transpose() * dNa[w], dnb = 2 * Nb.transpose() * dNb[w];
    const Mat3 dgc = -Na * dl[w] / na - l / na * dNa[w] + l / (na * na) * Na * dna;
    const Mat3 dgd = -Nb * dl[w] / nb - l / nb * dNb[w] + l / (nb * nb) * Nb * dnb;
    dg[0][w] = gc * dpc[w] + (pc - 1) * dgc + gd * dpd[w] + (pd - 1) * dgd;
    dg[1][w] = -gc * dpc[w] - pc * dgc - gd * dpd[w] - pd * dgd;
    dg[2][w] = dgc;
    dg[3][w] = dgd;
  }
  // How each vertex moves (e, u_c, u_d).
  const double J[4][3] = {{-1, -1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  Eigen::Matrix<double, 12, 12> H;
  for (int v = 0; v < 4; ++v)
    for (int u = 0; u < 4; ++u) {
      Mat3 b = Mat3::Zero();
      for (int w = 0; w < 3; ++w) b += J[u][w] * dg[v][w];
      H.block<3, 3>(3 * v, 3 * u) = b;
    }
  return H;
}

// Bending of one hinge, Eq. 4 with Eq. 5: k [1 - cos(theta - theta0)]
//   = k [1 - cos theta cos theta0 - sin theta sin theta0];
// dE/dtheta = k sin(theta - theta0) = k [sin theta cos theta0 - cos theta sin theta0] and, if
// asked, d2E/dtheta2 = k cos(theta - theta0).
inline double hinge_bending(double k, double cos_t0, double sin_t0, double cos_t, double sin_t,
                            double& dE_dtheta, double* d2E_dtheta2 = nullptr) {
  dE_dtheta = k * (sin_t * cos_t0 - cos_t * sin_t0);
  if (d2E_dtheta2) *d2E_dtheta2 = k * (cos_t * cos_t0 + sin_t * sin_t0);
  return k * (1.0 - cos_t * cos_t0 - sin_t * sin_t0);
}

// Eq. 15 weights each hinge's Eq. 4 energy b_h by w_h = A_alpha A_beta over the mean weight
// <w> = W/H (H hinges, W = sum_h w_h). The Energy caches 1/|N| = 1/(2A) per plaquette, so the
// weight and dw_h/dA_alpha = A_beta are taken from those (no division per area).
inline double eq15_weight(double inv_na, double inv_nb) {
  return 0.25 / (inv_na * inv_nb);
}
inline double eq15_weight_dA(double inv_n_other) {  // dw_h/dA of one plaquette: the other's area
  return 0.5 / inv_n_other;
}

// Eq. 15's normalization: F = H B / W with B = sum_h w_h b_h. F depends on the positions through
// B and W, so with F_B = H/W and F_W = -H B/W^2
//   dF = (H/W) sum_h [w_h db_h + (b_h - B/W) dw_h],
// and its second derivatives in (B, W), F_BB = 0, F_BW = -H/W^2, F_WW = 2 H B/W^3, form the
// (indefinite) middle matrix of the Hessian's rank-two part U C U^T, U = [dB, dW].
struct Eq15Normalization {
  double hinges;  // H
  double W;       // sum_h w_h
  double B = 0;   // sum_h w_h b_h (not needed by dF_dB)
  double energy() const { return hinges * B / W; }
  double dF_dB() const { return hinges / W; }  // the scale of each weighted hinge energy
  // dF/dw_h = F_B b_h + F_W = (H/W)(b_h - B/W): what a hinge's weight adds to the gradient.
  double dF_dweight(double b_h) const { return dF_dB() * (b_h - B / W); }
  Eigen::Matrix2d second_derivatives() const {
    Eigen::Matrix2d C;
    C << 0, -hinges / (W * W), -hinges / (W * W), 2 * hinges * B / (W * W * W);
    return C;
  }
};

// ---- Dead loads (optical tweezers). ----

// A constant force f on a junction at x: F = -f . x, gradient -f, no second derivative.
inline double dead_load(const Eigen::Vector3d& f, const Eigen::Vector3d& x) {
  return -f.dot(x);
}

// The paper's optical-tweezers grip (Figs. 6-8): the total force +F acts on the N+ = fraction N
// vertices "that have the largest x-coordinates at the beginning of the simulation", -F on the
// N- = fraction N with the smallest, f_n = +-F/N+- along x on each (fraction 0.05 in the paper).
// Ties are broken by index, so the choice is reproducible. Throws if fraction N rounds below 1.
struct TweezersGrip {
  std::vector<int> plus, minus;  // N+ (largest x first), N- (smallest x first); equal sizes
  double force_per_vertex(double total_force) const { return total_force / plus.size(); }
};
inline TweezersGrip tweezers_grip(const Eigen::Matrix3Xd& x, double fraction) {
  const int n = static_cast<int>(x.cols());
  const int count = static_cast<int>(std::lround(fraction * n));
  if (!(fraction > 0 && fraction <= 0.5) || count < 1)
    throw Error("tweezers load: fraction " + std::to_string(fraction) + " of " + std::to_string(n) +
                " vertices selects no vertex");
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return x(0, a) != x(0, b) ? x(0, a) < x(0, b) : a < b; });
  TweezersGrip grip;
  for (int i = 0; i < count; ++i) grip.plus.push_back(order[n - 1 - i]);
  for (int i = 0; i < count; ++i) grip.minus.push_back(order[i]);
  return grip;
}

}  // namespace erythro::core::kernels
