// gradient_order 2 (TotalLagrangian::quadratic_weights): B0_i grad_0 W_ij replaced by quadratic
// moving-least-squares weights omega_ij. With the basis p(d) = [1, d, d (x) d (upper triangle)] of
// d = (X_j - X_i)/h and A_i = V0_i W(0) e0 e0^T + sum_j f_ij V0_j W_ij p p^T,
// omega_ij = V0_j W_ij [A_i^-1 p(d_ij)]_grad / h, so F_i = sum_j f_ij (x_j - x_i) (x) omega_ij is
// exact for any quadratic motion. The linear correction is exact only for linear ones: in bending,
// the bilinear term x y of the displacement leaves it a first-order error at a free surface.
// omega_ij is not antisymmetric, so the pair force is the transpose of that F in full,
// f_i = sum_j f_ij (V0_i P_i omega_ij - V0_j P_j omega_ji) (still equal and opposite, still exact
// in energy; angular momentum as before, since P F^T = J sigma is symmetric). Where A_i is
// singular (too few neighbours) the particle keeps V0_j B0_i^T grad_0 W_ij.
#include <Eigen/Dense>
#include <cmath>

#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/total_lagrangian/TotalLagrangian.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
std::size_t TotalLagrangian<Dim>::quadratic_weights(SolverContext<Dim>& c) {
  ParticleStore<Dim>& p = c.p;
  const NeighbourList& list = pairs_.list();
  const std::vector<std::size_t>& split = pairs_.splits();
  const std::vector<std::uint32_t>& pair_of = pairs_.entry_pairs();
  double* const records = pairs_.records();
  const std::size_t S = pairs_.record_length(), f_slot = pairs_.f_slot();
  constexpr int M = 1 + Dim + Dim * (Dim + 1) / 2;  // 6 in 2D, 10 in 3D
  using VecM = Eigen::Matrix<double, M, 1>;
  using MatM = Eigen::Matrix<double, M, M>;
  const std::size_t N = p.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  const std::size_t U = pairs_.pairs();
  const double h = c.opt.h();
  std::vector<double>& omega_back = pairs_.omega_back();
  omega_back.assign(static_cast<std::size_t>(Dim) * U, 0.0);
  auto basis = [](const Vec<Dim>& d) {
    VecM p;
    p(0) = 1.0;
    int k = 1;
    for (int a = 0; a < Dim; ++a) p(k++) = d(a);
    for (int a = 0; a < Dim; ++a)
      for (int b = a; b < Dim; ++b) p(k++) = d(a) * d(b);
    return p;
  };
  std::size_t fallbacks = 0;
  with_kernel<Dim>(c.opt.kernel, [&](auto kernel) {
    // Particle i's weights for its entries [q0, q1); false if it keeps the linear correction.
    auto weights = [&](std::size_t i, std::size_t q0, std::size_t q1) {
      const Vec<Dim> Xi = load_vec<Dim>(p.reference_position, N, i);
      MatM A = MatM::Zero();
      A(0, 0) = ref_volume_[i] * kernel.W(0.0, h);  // the particle itself: the fit's constant
      for (std::size_t q = list.offset[i]; q < list.offset[i + 1]; ++q) {
        const std::size_t j = list.index[q];
        const std::size_t u = pair_of[q];
        const Vec<Dim> d = load_vec<Dim>(p.reference_position, N, j) - Xi;
        const VecM pb = basis(d / h);
        A.noalias() += (records[u * S + f_slot] * ref_volume_[j] * kernel.W(d.norm(), h)) * pb * pb.transpose();
      }
      // Scaled by h the basis is O(1): a Cholesky pivot below 1e-10 of the largest diagonal entry
      // means too few neighbours to fit a quadratic (a corner, a line of particles). A plain
      // Cholesky of our own: Eigen's LDLT of a fixed 10x10 trips a false -Wmaybe-uninitialized in
      // g++ 12's AVX-512 intrinsics.
      MatM Lc = MatM::Zero();
      bool ok = true;
      const double pivot_min = 1e-10 * A.diagonal().maxCoeff();
      for (int c = 0; c < M && ok; ++c) {
        double dcc = A(c, c);
        for (int k = 0; k < c; ++k) dcc -= Lc(c, k) * Lc(c, k);
        if (!(dcc > pivot_min)) { ok = false; break; }
        Lc(c, c) = std::sqrt(dcc);
        for (int r = c + 1; r < M; ++r) {
          double v = A(r, c);
          for (int k = 0; k < c; ++k) v -= Lc(r, k) * Lc(c, k);
          Lc(r, c) = v / Lc(c, c);
        }
      }
      auto solve = [&](VecM b) {  // A x = b by forward and back substitution with Lc
        for (int r = 0; r < M; ++r) {
          for (int k = 0; k < r; ++k) b(r) -= Lc(r, k) * b(k);
          b(r) /= Lc(r, r);
        }
        for (int r = M - 1; r >= 0; --r) {
          for (int k = r + 1; k < M; ++k) b(r) -= Lc(k, r) * b(k);
          b(r) /= Lc(r, r);
        }
        return b;
      };
      const Mat<Dim> B = load_mat<Dim>(p.correction, N, i);
      for (std::size_t q = q0; q < q1; ++q) {
        const std::size_t j = list.index[q];
        const std::size_t u = pair_of[q];
        const Vec<Dim> d = load_vec<Dim>(p.reference_position, N, j) - Xi;
        Vec<Dim> w;
        if (ok) {
          const VecM c = solve(basis(d / h));
          w = (ref_volume_[j] * kernel.W(d.norm(), h) / h) * c.template segment<Dim>(1);
        } else {
          w = ref_volume_[j] * (B.transpose() * pairs_.gradient(p.reference_position, i, j, u));  // the linear correction
        }
        double* out = j > i ? &records[u * S] : &omega_back[u * Dim];
        for (int a = 0; a < Dim; ++a) out[a] = w(a);
      }
      return ok;
    };
    // Two sweeps, because a fallback reads grad_0 W from the pair record that the owner's end
    // overwrites with its omega: first every particle's lower entries (the other end of pairs
    // owned below it; reads only), then every particle's own pairs (it reads and overwrites only
    // its own records).
#pragma omp parallel for schedule(static)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      weights(i, list.offset[i], split[i]);
    }
#pragma omp parallel for schedule(static) reduction(+ : fallbacks)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      fallbacks += weights(i, split[i], list.offset[i + 1]) ? 0 : 1;
    }
  });
  // B0 is folded into the weights (the fallbacks' included): the material pass's P B0 becomes P.
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) store_mat<Dim>(p.correction, N, static_cast<std::size_t>(ii), Mat<Dim>::Identity());
  return fallbacks;
}

template std::size_t TotalLagrangian<2>::quadratic_weights(SolverContext<2>&);
template std::size_t TotalLagrangian<3>::quadratic_weights(SolverContext<3>&);

}  // namespace sphimpact
