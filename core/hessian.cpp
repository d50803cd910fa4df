// Assembly of the Hessian of Eq. 1 (core/hessian.hpp) from the element kernels of
// core/kernels.hpp. The per-element formulas are the chain rule applied to the same
// expressions as the energy's value and gradient (docs/model.md, "Hessian").
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "base/error.hpp"
#include "core/energy.hpp"

namespace erythro::core {

using Mat3 = Eigen::Matrix3d;
using V3 = Eigen::Vector3d;

Eigen::VectorXd Hessian::apply(const Eigen::VectorXd& v) const {
  Eigen::VectorXd y = sparse.selfadjointView<Eigen::Upper>() * v;
  if (U.cols() > 0) y += U * (C * (U.transpose() * v));
  return y;
}

Eigen::MatrixXd Hessian::dense() const {
  Eigen::MatrixXd S = Eigen::MatrixXd(sparse);
  Eigen::MatrixXd H = S + S.transpose();
  H.diagonal() = S.diagonal();
  if (U.cols() > 0) H += U * C * U.transpose();
  return H;
}

HessianPattern::HessianPattern(const mesh::Topology& top) {
  const int nv = top.num_vertices();
  // Blocks: every junction, every link (a, b) and every hinge's apex pair (c, d).
  std::vector<std::vector<int>> lower(nv);
  for (int v = 0; v < nv; ++v) lower[v].push_back(v);
  auto couple = [&](int u, int v) {
    if (u > v) std::swap(u, v);
    lower[v].push_back(u);
  };
  for (const auto& l : top.links()) couple(l[0], l[1]);
  for (const auto& h : top.hinges()) couple(h.c, h.d);
  lower_start_.assign(nv + 1, 0);
  for (int v = 0; v < nv; ++v) {
    auto& L = lower[v];
    std::sort(L.begin(), L.end());
    L.erase(std::unique(L.begin(), L.end()), L.end());
    lower_start_[v + 1] = lower_start_[v] + static_cast<int>(L.size());
    lower_.insert(lower_.end(), L.begin(), L.end());
  }
  // Column 3v + s holds, for each u < v, rows 3u..3u+2, then rows 3v..3v+s of the diagonal block.
  col_ptr_.assign(3 * nv + 1, 0);
  for (int v = 0; v < nv; ++v) {
    const int below = static_cast<int>(lower[v].size()) - 1;
    for (int s = 0; s < 3; ++s) {
      const int col = 3 * v + s;
      for (int u : lower[v])
        for (int r = 0; r < 3; ++r)
          if (u < v || r <= s) rows_.push_back(3 * u + r);
      col_ptr_[col + 1] = col_ptr_[col] + 3 * below + s + 1;
    }
  }
}

Eigen::SparseMatrix<double> HessianPattern::matrix() const {
  const int n = static_cast<int>(col_ptr_.size()) - 1;
  Eigen::SparseMatrix<double> m(n, n);
  m.resizeNonZeros(static_cast<int>(rows_.size()));
  std::copy(col_ptr_.begin(), col_ptr_.end(), m.outerIndexPtr());
  std::copy(rows_.begin(), rows_.end(), m.innerIndexPtr());
  std::fill(m.valuePtr(), m.valuePtr() + rows_.size(), 0.0);
  return m;
}

namespace {

// Adds a symmetric element matrix over junctions verts[0..K) into the upper-triangle storage.
template <int K>
void scatter(const HessianPattern& p, double* val, const std::array<int, K>& verts,
             const Eigen::Matrix<double, 3 * K, 3 * K>& h) {
  for (int i = 0; i < K; ++i)
    for (int j = i; j < K; ++j) {
      int u = verts[i], v = verts[j];
      const bool swap = u > v;
      if (swap) std::swap(u, v);
      const int offset = p.block_offset(u, v);
      for (int s = 0; s < 3; ++s) {
        double* column = val + p.column(v, s) + offset;
        for (int r = 0; r < (u == v ? s + 1 : 3); ++r)
          // Entry (3u + r, 3v + s) of the element matrix, in its local numbering.
          column[r] += swap ? h(3 * j + r, 3 * i + s) : h(3 * i + r, 3 * j + s);
      }
    }
}

// Area, 1/|N| = 1/(2A), unit normal and area gradients of every plaquette.
struct Plaquette {
  double A, inv_n;
  V3 n, N;
  std::array<V3, 3> gA;  // dA/dx_k
};

}  // namespace

bool Energy::hessian(const mesh::Points& x, Hessian& H, HessianKind kind) const {
  const mesh::Topology& top = *topology_;
  const int nv = top.num_vertices(), nl = top.num_links(), nt = top.num_triangles();
  const bool convex = kind == HessianKind::convex;
  if (x.cols() != nv) throw Error("hessian: positions do not match the network");
  if (!pattern_) pattern_ = std::make_shared<HessianPattern>(top);
  if (H.sparse.rows() != 3 * nv || H.sparse.nonZeros() == 0) H.sparse = pattern_->matrix();
  double* val = H.sparse.valuePtr();
  std::fill(val, val + H.sparse.nonZeros(), 0.0);
  const HessianPattern& pat = *pattern_;
  auto X = [&](int v) -> V3 { return x.col(v); };

  // Plaquette geometry and the global sums.
  std::vector<Plaquette> pl(nt);
  double area = 0, volume = 0;
  Eigen::VectorXd gArea = Eigen::VectorXd::Zero(3 * nv), gVol = Eigen::VectorXd::Zero(3 * nv);
  for (int t = 0; t < nt; ++t) {
    const auto& f = top.triangles()[t];
    const V3 x0 = X(f[0]), x1 = X(f[1]), x2 = X(f[2]);
    Plaquette& q = pl[t];
    q.N = (x1 - x0).cross(x2 - x0);
    const double nn = q.N.norm();
    if (!(nn > 0 && std::isfinite(nn))) return false;
    q.A = 0.5 * nn;
    q.inv_n = 1.0 / nn;
    q.n = q.N / nn;
    for (int k = 0; k < 3; ++k) {
      q.gA[k] = kernels::area_gradient(q.n, X(f[(k + 1) % 3]), X(f[(k + 2) % 3]));
      gArea.segment<3>(3 * f[k]) += q.gA[k];
      gVol.segment<3>(3 * f[k]) += q.N / 6.0;
    }
    area += q.A;
    volume += kernels::volume_element(x0, x1, x2);
  }

  const Parameters& p = params_;
  const bool on_surf = active(Term::surface), on_vol = active(Term::volume),
             on_plaq = active(Term::plaquette), on_wlc = active(Term::wlc),
             on_bend = active(Term::bending);
  const bool eq15 = on_bend && p.bending == BendingModel::eq15;
  const double c_surf = on_surf ? surface_.dF_dQ(area) : 0.0;  // Eq. 3
  const double c_vol = on_vol ? volume_.dF_dQ(volume) : 0.0;   // Eq. 2

  // Links (the link law; Eq. 9 by default): d2V/dxa2 = V'' u u^T + (V'/L)(I - u u^T); blocks
  // +K at (a,a), (b,b), -K at (a,b). The convex kind clamps both V'' and V'/L at 0 (the WLC,
  // FENE and hardening laws have V'' > 0; a table whose force falls does not).
  if (on_wlc) {
    for (int i = 0; i < nl; ++i) {
      const auto& l = top.links()[i];
      const double lmax = link_lmax(i);
      const V3 d = X(l[0]) - X(l[1]);
      const double L = d.norm();
      if (!(L > 0 && L < lmax)) return false;
      double tension, stiffness;
      link_derivatives(i, L, tension, stiffness);
      Mat3 K;
      if (convex) {
        const V3 u = d / L;
        const Mat3 uu = u * u.transpose();
        K = std::max(stiffness, 0.0) * uu + std::max(tension / L, 0.0) * (Mat3::Identity() - uu);
      } else {
        K = kernels::link_hessian(tension, stiffness, Vec3(d), Vec3::Zero());
      }
      Eigen::Matrix<double, 6, 6> h;
      h << K, -K, -K, K;
      scatter<2>(pat, val, {l[0], l[1]}, h);
    }
  }

  // Plaquettes: (c_surf + dE/dA) d2A + d2E/dA2 gA gA^T (Eqs. 3, 7), and c_vol d2Omega (Eq. 2).
  const bool tri_terms = on_plaq || (!convex && (on_surf || on_vol));
  if (tri_terms) {
    for (int t = 0; t < nt; ++t) {
      const auto& f = top.triangles()[t];
      const Plaquette& q = pl[t];
      double a = c_surf, b = 0;
      if (on_plaq) {
        const double C = Cq_per_triangle_.empty() ? Cq_ : Cq_per_triangle_[t];
        a += p.scale_plaquette * kernels::plaquette_dE_dA(C, p.q, 1.0 / q.A);
        b = p.scale_plaquette * kernels::plaquette_d2E_dA2(C, p.q, 1.0 / q.A);
      }
      Eigen::Matrix<double, 9, 1> g;
      for (int k = 0; k < 3; ++k) g.segment<3>(3 * k) = q.gA[k];
      Eigen::Matrix<double, 9, 9> h = b * g * g.transpose();
      if (!convex) {
        const auto HA = kernels::area_hessian(X(f[0]), X(f[1]), X(f[2]));
        const auto HV = kernels::volume_element_hessian(X(f[0]), X(f[1]), X(f[2]));
        for (int k = 0; k < 3; ++k)
          for (int j = 0; j < 3; ++j)
            h.block<3, 3>(3 * k, 3 * j) += a * HA[k][j] + c_vol * HV[k][j];
      }
      scatter<3>(pat, val, {f[0], f[1], f[2]}, h);
    }
  }

  // Hinges, Eq. 4: E'' g g^T + E' d2theta per hinge; Eq. 15 weights them by A_alpha A_beta
  // over the mean (see below).
  H.U.resize(3 * nv, 0);
  H.C.resize(0, 0);
  if (on_bend) {
    using V12 = Eigen::Matrix<double, 12, 1>;
    using M12 = Eigen::Matrix<double, 12, 12>;
    struct HingeLocal {
      double b, dE, d2E, w;
      V12 gtheta;
    };
    std::vector<HingeLocal> hl(nl);
    kernels::Eq15Normalization eq{double(nl), 0.0};
    for (int i = 0; i < nl; ++i) {
      const auto& h = top.hinges()[i];
      const V3 xa = X(h.a), xb = X(h.b), xc = X(h.c), xd = X(h.d);
      const kernels::HingeAngle ang =
          kernels::hinge_angle(xa, xb, xc, xd, pl[h.alpha].N, pl[h.beta].N);
      const kernels::HingeGradient g = kernels::hinge_gradient(ang, pl[h.alpha].N, pl[h.beta].N);
      HingeLocal& L = hl[i];
      L.b = kernels::hinge_bending(k_bend_, cos_t0_, sin_t0_, ang.cos_theta, ang.sin_theta, L.dE,
                                   &L.d2E);
      const Vec3* gv[4] = {&g.a, &g.b, &g.c, &g.d};
      for (int v = 0; v < 4; ++v)
        for (int c = 0; c < 3; ++c) L.gtheta[3 * v + c] = (*gv[v])[c];
      L.w = kernels::eq15_weight(pl[h.alpha].inv_n, pl[h.beta].inv_n);
      eq.B += L.b * L.w;
      eq.W += L.w;
    }
    // Eq. 15 (kernels::Eq15Normalization): E = n B / W, B = sum_h b_h w_h, W = sum_h w_h. Then
    //   d2E = sum_h [(n/W)(w_h d2b_h + db_h dw_h^T + dw_h db_h^T) + dE/dw_h d2w_h] + U C U^T,
    // the sum sparse, U = [dB, dW] and C the second derivatives of E in (B, W).
    Eigen::VectorXd gB, gW;
    if (eq15) gB = gW = Eigen::VectorXd::Zero(3 * nv);
    for (int i = 0; i < nl; ++i) {
      const auto& h = top.hinges()[i];
      const HingeLocal& L = hl[i];
      const std::array<int, 4> verts{h.a, h.b, h.c, h.d};
      M12 m;
      if (!eq15) {
        m = (convex ? std::max(L.d2E, 0.0) : L.d2E) * L.gtheta * L.gtheta.transpose();
        if (!convex) m += L.dE * kernels::hinge_angle_hessian(X(h.a), X(h.b), X(h.c), X(h.d));
      } else {
        // Local order a, b, c, d; alpha = (a, b, c), beta = (b, a, d).
        const Plaquette &qa = pl[h.alpha], &qb = pl[h.beta];
        int ma[3], mb[3];  // corner k of the stored plaquettes -> local index
        for (int k = 0; k < 3; ++k) {
          const int va = top.triangles()[h.alpha][k], vb = top.triangles()[h.beta][k];
          ma[k] = va == h.a ? 0 : va == h.b ? 1 : 2;
          mb[k] = vb == h.b ? 1 : vb == h.a ? 0 : 3;
        }
        V12 gAa = V12::Zero(), gAb = V12::Zero();
        for (int k = 0; k < 3; ++k) {
          gAa.segment<3>(3 * ma[k]) = qa.gA[k];
          gAb.segment<3>(3 * mb[k]) = qb.gA[k];
        }
        // dw_h = A_beta dA_alpha + A_alpha dA_beta.
        const double dw_dAa = kernels::eq15_weight_dA(qb.inv_n),
                     dw_dAb = kernels::eq15_weight_dA(qa.inv_n);
        const V12 gw = dw_dAa * gAa + dw_dAb * gAb;
        const V12 gb = L.dE * L.gtheta;
        const double scale = eq.dF_dB();
        m = (scale * L.w * (convex ? std::max(L.d2E, 0.0) : L.d2E)) * L.gtheta *
            L.gtheta.transpose();
        if (!convex) {
          m += (scale * L.w * L.dE) * kernels::hinge_angle_hessian(X(h.a), X(h.b), X(h.c), X(h.d));
          // d2w_h = A_beta d2A_alpha + A_alpha d2A_beta + gAa gAb^T + gAb gAa^T.
          const auto& fa = top.triangles()[h.alpha];
          const auto& fb = top.triangles()[h.beta];
          const auto HAa = kernels::area_hessian(X(fa[0]), X(fa[1]), X(fa[2]));
          const auto HAb = kernels::area_hessian(X(fb[0]), X(fb[1]), X(fb[2]));
          M12 d2w = gAa * gAb.transpose() + gAb * gAa.transpose();
          for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j) {
              d2w.block<3, 3>(3 * ma[k], 3 * ma[j]) += dw_dAa * HAa[k][j];
              d2w.block<3, 3>(3 * mb[k], 3 * mb[j]) += dw_dAb * HAb[k][j];
            }
          m += eq.dF_dweight(L.b) * d2w + scale * (gb * gw.transpose() + gw * gb.transpose());
        }
        for (int v = 0; v < 4; ++v) {
          gB.segment<3>(3 * verts[v]) += L.w * gb.segment<3>(3 * v) + L.b * gw.segment<3>(3 * v);
          gW.segment<3>(3 * verts[v]) += gw.segment<3>(3 * v);
        }
      }
      scatter<4>(pat, val, verts, m);
    }
    if (eq15) {
      Eigen::Matrix2d C = eq.second_derivatives();
      Eigen::MatrixXd U(3 * nv, 2);
      U << gB, gW;
      if (convex) {
        // Keep the positive part of U C U^T: with U = Q R, eigen-decompose R C R^T.
        Eigen::HouseholderQR<Eigen::MatrixXd> qr(U);
        const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(3 * nv, 2);
        const Eigen::Matrix2d R = qr.matrixQR().topRows<2>().triangularView<Eigen::Upper>();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(R * C * R.transpose());
        U = Q * es.eigenvectors();
        C = es.eigenvalues().cwiseMax(0.0).asDiagonal();
      }
      H.U = U;
      H.C = C;
    }
  }

  // Surface and volume, Eqs. 3 and 2: rank-one parts d2F/dA2 gA gA^T and d2F/dV2 gV gV^T.
  auto add_rank_one = [&](const Eigen::VectorXd& g, double coef) {
    const int k = static_cast<int>(H.U.cols());
    H.U.conservativeResize(3 * nv, k + 1);
    H.U.col(k) = g;
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(k + 1, k + 1);
    C.topLeftCorner(k, k) = H.C;
    C(k, k) = coef;
    H.C = C;
  };
  if (on_surf) add_rank_one(gArea, surface_.d2F_dQ2());
  if (on_vol) add_rank_one(gVol, volume_.d2F_dQ2());
  return true;
}

}  // namespace erythro::core
