// Total-Lagrangian SPH (Vignjevic, Reveles & Campbell 2006; Ganzenmueller 2015): neighbours,
// kernel gradients and their correction are taken once in the reference configuration X,
//   F_i    = sum_j f_ij V0_j (x_j - x_i) (x) G0_ij,     G0_ij = grad_0 W(X_i - X_j) B0_i,
//   Fdot_i = sum_j f_ij V0_j (v_j - v_i) (x) G0_ij,     L_i = Fdot_i F_i^-1,
//   B0_i   = [ sum_j f_ij V0_j (X_j - X_i) (x) grad_0 W_ij ]^-1,
// the same material update as the updated-Lagrangian solver (Jaumann rate from L, J2 return,
// EOS), then the first Piola-Kirchhoff stress P = J tau F^-T and the force
//   f_i = sum_j f_ij V0_i V0_j (P_i B0_i + P_j B0_j) grad_0 W_ij  + viscosity + hourglass,
// the exact transpose of Fdot (so sum f.v = -sum V0 P : Fdot: energy and momentum as in UL).
// Hourglass control (Ganzenmueller 2015): the pair's deviation from the affine map F,
//   delta_ij = ((F_i + F_j) X_ij - 2 x_ij) . x_ij / |x_ij|,
//   f_i += alpha/2 sum_j V0_i V0_j W0_ij / |X_ij|^2 E delta_ij x_ij / |x_ij|,
// a central pair force (momentum exact) whose work is tracked as numerical work. A spring of
// stiffness E resists a plastic hinge's real non-affine deformation too, which the flow stress
// does not scale: on the struck cantilever with sigma0 / E 4x smaller (energy ratio 165) it took
// 5 % of the impact energy and cut the final deflection from 1.03 (alpha = 0) to 0.92 of theory.
// So in elastic-plastic bodies (hourglass_yield) each pair's spring yields: with the pair strain
// e = delta / |x_ij| (x 2) its elastic part e - s stays within 2 (flow stress) / E and the excess
// slips into s, kept per pair. Elastic bodies, and pairs that never slipped, are unchanged.
//
// Pairs. The reference list is fixed, so each unordered pair {i, j} is numbered once (u, owned by
// its lower index) and its reference data kept once: grad_0 W_ij (antisymmetric, the entry of the
// higher index uses -g; past a core's cache only the scalar s of g = s X_ij, rebuilt at each use),
// W0_ij / |X_ij|^2 for the hourglass term, and f_ij. Every pair force is
// antisymmetric (stress, viscosity and hourglass all are), so the force pass computes each pair
// once into a per-pair buffer, in parallel over owners, and then every particle gathers its pairs
// in its fixed neighbour order: half the pair arithmetic, and still bit-identical for any number of
// threads (no particle is written by two threads, no sum depends on the schedule).
// There is no tensile instability in this frame, so the artificial stress is not applied.
//
// gradient_order 2 replaces B0_i grad_0 W_ij by quadratic moving-least-squares weights omega_ij
// (tl_quadratic_weights): with the basis p(d) = [1, d, d (x) d (upper triangle)] of d = (X_j - X_i)/h
// and A_i = V0_i W(0) e0 e0^T + sum_j f_ij V0_j W_ij p p^T, omega_ij = V0_j W_ij [A_i^-1 p(d_ij)]_grad / h,
// so F_i = sum_j f_ij (x_j - x_i) (x) omega_ij is exact for any quadratic motion. The linear
// correction is exact only for linear ones: in bending, the bilinear term x y of the displacement
// leaves it a first-order error at a free surface (the outer row's bending strain 7 % low at 10
// particles through the thickness). omega_ij is not antisymmetric, so the pair force is the
// transpose of that F in full, f_i = sum_j f_ij (V0_i P_i omega_ij - V0_j P_j omega_ji) (still equal
// and opposite, still exact in energy; angular momentum as before, since P F^T = J sigma is
// symmetric). Where A_i is singular (too few neighbours) the particle keeps V0_j B0_i^T grad_0 W_ij.
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <type_traits>

#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/MaterialPass.h"
#include "sphimpact/solver/Simulation.h"
#include "sphimpact/solver/ThreadRange.h"
#include "sphimpact/solver/Wavefront.h"

namespace sphimpact {
using namespace detail;

template <int Dim>
void Simulation<Dim>::tl_setup() {
  const std::size_t N = p_.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  const double radius = support_radius();
  PhaseTimer timer(times_.neighbour_search);  // the reference list and its per-pair data, once
  build_neighbour_list<Dim>(p_.reference_position.data(), N, radius, p_.body.data(), GroupMode::Same, ref_list_);
  // Each particle's neighbours in ascending index: the lower ones (j < i) first, then the ones it
  // owns (j > i) from ref_split_[i] on, so the pair loops need no branch on j < i (in Morton order
  // that test is a coin toss to the branch predictor) and read their neighbours in memory order.
  const std::size_t P = ref_list_.size();
  ref_split_.assign(N, 0);
  auto row_begin = [&](std::size_t i) { return ref_list_.index.begin() + static_cast<std::ptrdiff_t>(ref_list_.offset[i]); };
  auto row_end = [&](std::size_t i) { return ref_list_.index.begin() + static_cast<std::ptrdiff_t>(ref_list_.offset[i + 1]); };
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    std::sort(row_begin(i), row_end(i));
    ref_split_[i] = static_cast<std::size_t>(std::upper_bound(row_begin(i), row_end(i), static_cast<std::uint32_t>(i)) -
                                             ref_list_.index.begin());
  }
  // Number the unordered pairs: u in the order of the owners' entries.
  ref_entry_pair_.assign(P, 0);
  std::size_t U = 0;
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t q = ref_split_[i]; q < ref_list_.offset[i + 1]; ++q) ref_entry_pair_[q] = static_cast<std::uint32_t>(U++);
  if (U > 0xFFFFFFFFull) throw std::runtime_error("more than 2^32 particle pairs");
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {  // the higher index's entry points to the owner's pair
    const std::size_t i = static_cast<std::size_t>(ii);
    for (std::size_t q = ref_list_.offset[i]; q < ref_split_[i]; ++q) {
      const std::size_t j = ref_list_.index[q];
      const auto it = std::lower_bound(row_begin(j), row_end(j), static_cast<std::uint32_t>(i));
      ref_entry_pair_[q] = ref_entry_pair_[static_cast<std::size_t>(it - ref_list_.index.begin())];
    }
  }
  ref_volume_.assign(N, 0.0);
  for (const Body& b : bodies_)
    for (std::size_t i = b.begin; i < b.end; ++i) ref_volume_[i] = p_.mass[i] / b.material.density;
  // Order 2's omega needs Dim slots. Order 1 keeps grad_0 W as Dim doubles too while the records
  // fit in a core's cache: there rebuilding s X_ij at every use costs more than the bytes it saves
  // (PySPH's plate, 1593 particles, all scalar: 7 % slower). Beyond, it keeps the scalar s: the 3D
  // block of 97 336 particles 0.50 against 0.38 M particle-steps/s on one thread and 14 % less
  // memory; a 2D plate of 1e5, 2-7 % faster.
  ref_record_ = opt_.gradient_order == 1 && pairs_beyond_cache(U) ? kScalarRecord : kVectorRecord;
  pair_ref_.assign(ref_record_ * U, 0.0);
  tl_pair_factors();
  tl_ring_setup(U);
  bool plastic = false;
  for (const Body& b : bodies_) plastic = plastic || b.material.strength.plastic();
  hg_slip_.assign(opt_.hourglass_yield && opt_.hourglass_alpha > 0.0 && plastic ? U : 0, 0.0);
  hg_force_.assign(static_cast<std::size_t>(Dim) * N, 0.0);
  hg_power_.assign(N, 0.0);
  const double h = opt_.h();
  with_kernel<Dim>(opt_.kernel, [&](auto kernel) {
#pragma omp parallel for schedule(static)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const Vec<Dim> Xi = load_vec<Dim>(p_.reference_position, N, i);
      for (std::size_t q = ref_split_[i]; q < ref_list_.offset[i + 1]; ++q) {
        const std::size_t j = ref_list_.index[q];
        const std::size_t u = ref_entry_pair_[q];
        const Vec<Dim> Xij = Xi - load_vec<Dim>(p_.reference_position, N, j);
        const double R = Xij.norm();
        const double sr = kernel.dW(R, h) / R;  // grad_0 of W_ij at i: sr X_ij
        double* rec = &pair_ref_[u * ref_record_];
        if (scalar_records()) {
          rec[0] = sr;
        } else {
          const Vec<Dim> g = sr * Xij;
          for (int a = 0; a < Dim; ++a) rec[a] = g(a);
        }
        rec[ref_hg()] = kernel.W(R, h) / (R * R);
      }
    }
  });
  const double min_det = std::pow(opt_.correction_threshold, Dim);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Vec<Dim> Xi = load_vec<Dim>(p_.reference_position, N, i);
    Mat<Dim> K = Mat<Dim>::Zero();
    for (std::size_t q = ref_list_.offset[i]; q < ref_list_.offset[i + 1]; ++q) {
      const std::size_t j = ref_list_.index[q];
      const Vec<Dim> g = ref_gradient(i, j, ref_entry_pair_[q]);
      const Vec<Dim> Xij = Xi - load_vec<Dim>(p_.reference_position, N, j);
      K.noalias() -= (pair_ref_[ref_entry_pair_[q] * ref_record_ + ref_f()] * ref_volume_[j] * Xij) * g.transpose();  // (X_j - X_i) (x) g
    }
    Mat<Dim> B = Mat<Dim>::Identity();
    if (opt_.kernel_correction) {
      const double det = K.determinant();
      if (std::isfinite(det) && det > min_det) B = K.inverse();
    }
    store_mat<Dim>(p_.correction, N, i, B);
  }
  if (opt_.gradient_order == 2) n_fallbacks_ += tl_quadratic_weights();
  tl_lower_records();
  tl_ready_ = true;
}

template <int Dim>
std::size_t Simulation<Dim>::tl_quadratic_weights() {
  constexpr int M = 1 + Dim + Dim * (Dim + 1) / 2;  // 6 in 2D, 10 in 3D
  using VecM = Eigen::Matrix<double, M, 1>;
  using MatM = Eigen::Matrix<double, M, M>;
  const std::size_t N = p_.n;
  const std::int64_t NN = static_cast<std::int64_t>(N);
  const std::size_t U = pair_ref_.size() / ref_record_;
  const double h = opt_.h();
  pair_omega_back_.assign(static_cast<std::size_t>(Dim) * U, 0.0);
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
  with_kernel<Dim>(opt_.kernel, [&](auto kernel) {
    // Particle i's weights for its entries [q0, q1); false if it keeps the linear correction.
    auto weights = [&](std::size_t i, std::size_t q0, std::size_t q1) {
      const Vec<Dim> Xi = load_vec<Dim>(p_.reference_position, N, i);
      MatM A = MatM::Zero();
      A(0, 0) = ref_volume_[i] * kernel.W(0.0, h);  // the particle itself: the fit's constant
      for (std::size_t q = ref_list_.offset[i]; q < ref_list_.offset[i + 1]; ++q) {
        const std::size_t j = ref_list_.index[q];
        const std::size_t u = ref_entry_pair_[q];
        const Vec<Dim> d = load_vec<Dim>(p_.reference_position, N, j) - Xi;
        const VecM pb = basis(d / h);
        A.noalias() += (pair_ref_[u * ref_record_ + ref_f()] * ref_volume_[j] * kernel.W(d.norm(), h)) * pb * pb.transpose();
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
      const Mat<Dim> B = load_mat<Dim>(p_.correction, N, i);
      for (std::size_t q = q0; q < q1; ++q) {
        const std::size_t j = ref_list_.index[q];
        const std::size_t u = ref_entry_pair_[q];
        const Vec<Dim> d = load_vec<Dim>(p_.reference_position, N, j) - Xi;
        Vec<Dim> w;
        if (ok) {
          const VecM c = solve(basis(d / h));
          w = (ref_volume_[j] * kernel.W(d.norm(), h) / h) * c.template segment<Dim>(1);
        } else {
          w = ref_volume_[j] * (B.transpose() * ref_gradient(i, j, u));  // the linear correction
        }
        double* out = j > i ? &pair_ref_[u * ref_record_] : &pair_omega_back_[u * Dim];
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
      weights(i, ref_list_.offset[i], ref_split_[i]);
    }
#pragma omp parallel for schedule(static) reduction(+ : fallbacks)
    for (std::int64_t ii = 0; ii < NN; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      fallbacks += weights(i, ref_split_[i], ref_list_.offset[i + 1]) ? 0 : 1;
    }
  });
  // B0 is folded into the weights (the fallbacks' included): the material pass's P B0 becomes P.
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) store_mat<Dim>(p_.correction, N, static_cast<std::size_t>(ii), Mat<Dim>::Identity());
  return fallbacks;
}

// The force pass's pair storage (tl_forces): the whole pair_out_ array, or per-thread rings. A
// block's gathers read pair numbers from the smallest lower-neighbour pair of its first particles
// up to the last pair its own particles own; with blocks of at most kForceBlock particles that
// span is at most W = max_i (first pair owned by i + kForceBlock - first pair of i's lowest
// neighbour), so a ring of more than W records is never overwritten before it is read. The sweep
// order of long bodies keeps W small (plate H/dx = 100: about 5000); Morton order of a compact body
// does not, and that body keeps pair_out_.
template <int Dim>
void Simulation<Dim>::tl_ring_setup(std::size_t U) {
  const std::size_t N = p_.n;
  std::vector<std::size_t> pair_begin(N + 1, 0);  // i owns pairs [pair_begin[i], pair_begin[i + 1])
  for (std::size_t i = 0; i < N; ++i) pair_begin[i + 1] = pair_begin[i] + (ref_list_.offset[i + 1] - ref_split_[i]);
  std::size_t window = 0;
  ref_reach_ = 0;
  for (std::size_t i = 0; i < N; ++i) {
    const bool lower = ref_list_.offset[i] < ref_split_[i];
    const std::size_t first = lower ? ref_entry_pair_[ref_list_.offset[i]] : pair_begin[i];
    if (lower) ref_reach_ = std::max<std::size_t>(ref_reach_, i - ref_list_.index[ref_list_.offset[i]]);
    window = std::max<std::size_t>(window, pair_begin[std::min(i + kForceBlock, N)] - first);
  }
  std::size_t ring = 1;
  while (ring <= window) ring <<= 1;
  const bool blocked = pairs_beyond_cache(U);
  ring_size_ = blocked && ring * kPairRecord * sizeof(double) <= kRingBytes ? ring : 0;
  pair_ring_.clear();
  pair_out_.assign(ring_size_ ? 0 : static_cast<std::size_t>(kPairRecord) * U, 0.0);
}

template <int Dim>
void Simulation<Dim>::tl_reserve_rings() {
  const std::size_t size = max_threads() * ring_size_ * kPairRecord;
  if (ring_size_ > 0 && pair_ring_.size() < size) pair_ring_.assign(size, 0.0);
}

template <int Dim>
void Simulation<Dim>::tl_pair_factors() {
  const std::size_t N = p_.n;
  for (std::size_t u = 0; u * ref_record_ < pair_ref_.size(); ++u) pair_ref_[u * ref_record_ + ref_f()] = 1.0;
  ref_unit_.assign(N, 1);
  if (factors_.size() > 0)
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t q = ref_split_[i]; q < ref_list_.offset[i + 1]; ++q) {
        const std::size_t j = ref_list_.index[q];
        const double f = factors_.get(p_.id[i], p_.id[j]);
        pair_ref_[ref_entry_pair_[q] * ref_record_ + ref_f()] = f;
        if (f != 1.0) ref_unit_[i] = ref_unit_[j] = 0;
      }
  ref_all_unit_ = std::find(ref_unit_.begin(), ref_unit_.end(), 0) == ref_unit_.end();
  if (tl_ready_) tl_lower_records();  // the copies follow f (in tl_setup: built once at the end)
}

// A compact body in Morton order, blocked without rings: a particle's lower neighbours own pairs
// whose numbers lie up to a quarter of the body back, so in the gather of F each lower entry's
// record was a cache miss (the 3D block of 97 336 particles: a third of its rates pass). The
// gather's copy of what it needs of them, in its row order: (s, f) with the scalar records,
// (omega_ji, f) with order 2's. Long bodies (rings) have those records in cache already.
template <int Dim>
void Simulation<Dim>::tl_lower_records() {
  lower_ref_.clear();
  ref_lower_begin_.clear();
  // Blocked without rings: pair_out_ exists (rings leave it empty) and exceeds the cache.
  if (!pairs_beyond_cache(pair_out_.size() / kPairRecord)) return;
  const std::size_t N = p_.n;
  const bool quadratic = opt_.gradient_order == 2;
  const std::size_t len = quadratic ? Dim + 1 : 2;
  ref_lower_begin_.assign(N, 0);
  std::size_t l = 0;
  for (std::size_t i = 0; i < N; ++i) {
    ref_lower_begin_[i] = l;
    l += ref_split_[i] - ref_list_.offset[i];
  }
  lower_ref_.assign(len * l, 0.0);
  const std::int64_t NN = static_cast<std::int64_t>(N);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < NN; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    double* out = &lower_ref_[len * ref_lower_begin_[i]];
    for (std::size_t q = ref_list_.offset[i]; q < ref_split_[i]; ++q, out += len) {
      const std::size_t u = ref_entry_pair_[q];
      const double* rec = &pair_ref_[u * ref_record_];
      if (quadratic) {
        for (int a = 0; a < Dim; ++a) out[a] = pair_omega_back_[u * Dim + a];
      } else {
        out[0] = rec[0];
      }
      out[len - 1] = rec[ref_f()];
    }
  }
}

// F, Fdot and L = Fdot F^-1 of each particle, fused with its material update (MaterialPass.h).
template <int Dim>
void Simulation<Dim>::tl_rates(double dt) {
  PhaseTimer timer(times_.rates);
  tl_with_gradient([&](const auto& gradient) { update_materials(dt, gradient); });
}

// then(gradient), gradient(i) storing particle i's F and L = Fdot F^-1 (returns 0: no fallback).
template <int Dim>
template <class Then>
void Simulation<Dim>::tl_with_gradient(const Then& then) {
  const std::size_t N = p_.n;
  const bool quadratic = opt_.gradient_order == 2;
  // No pair broken: order 2 reads no f from the pair records (x 1 is exact: same bits). The
  // lower-entry copy keeps its f beside omega, in the same cache line, and still reads it.
  const bool unit = ref_all_unit_;
  auto gradient = [&](std::size_t i) -> std::size_t {
    const Vec<Dim> xi = load_vec<Dim>(p_.position, N, i), vi = load_vec<Dim>(p_.velocity, N, i);
    Mat<Dim> F = Mat<Dim>::Zero(), Fd = Mat<Dim>::Zero();
    if (quadratic) {
      // omega of this end of each pair: the owner's slot for owned entries, the other for lower ones.
      // Inline by force: with the force pass's four variants g++'s LTO kept it out of line (the
      // rates pass 150 against 114 ns per particle-step on plate H/dx 10).
      auto gather = [&](std::size_t q0, std::size_t q1, bool owned) SPHIMPACT_INLINE {
        for (std::size_t q = q0; q < q1; ++q) {
          const std::size_t j = ref_list_.index[q];
          const std::size_t u = ref_entry_pair_[q];
          const double f = unit ? 1.0 : pair_ref_[u * kVectorRecord + kVectorRecord - 1];
          const double* om = owned ? &pair_ref_[u * kVectorRecord] : &pair_omega_back_[u * Dim];
          Vec<Dim> w;
          for (int a = 0; a < Dim; ++a) w(a) = f * om[a];
          F.noalias() += (load_vec<Dim>(p_.position, N, j) - xi) * w.transpose();
          Fd.noalias() += (load_vec<Dim>(p_.velocity, N, j) - vi) * w.transpose();
        }
      };
      if (lower_ref_.empty()) {
        gather(ref_list_.offset[i], ref_split_[i], false);  // omega_ij of the other end of j's pair
      } else {  // the same (omega, f), copied in this row's order
        const double* low = &lower_ref_[ref_lower_begin_[i] * (Dim + 1)];
        for (std::size_t q = ref_list_.offset[i]; q < ref_split_[i]; ++q, low += Dim + 1) {
          const std::size_t j = ref_list_.index[q];
          Vec<Dim> w;
          for (int a = 0; a < Dim; ++a) w(a) = low[Dim] * low[a];
          F.noalias() += (load_vec<Dim>(p_.position, N, j) - xi) * w.transpose();
          Fd.noalias() += (load_vec<Dim>(p_.velocity, N, j) - vi) * w.transpose();
        }
      }
      gather(ref_split_[i], ref_list_.offset[i + 1], true);
    } else {
      if (scalar_records()) {
        // Seen from i, the pair's gradient is s (X_i - X_j) whichever end owns it: taken here as
        // s (X_j - X_i) with the volume negated. Negations are exact, so each term has the bits
        // of the stored g = s X_oj (o the owner) times the signed volume of the branch below.
        const Vec<Dim> Xi = load_vec<Dim>(p_.reference_position, N, i);
        auto term = [&](std::size_t j, double sr, double f) SPHIMPACT_INLINE {
          const Vec<Dim> Xji = load_vec<Dim>(p_.reference_position, N, j) - Xi;
          Vec<Dim> g;
          for (int a = 0; a < Dim; ++a) g(a) = sr * Xji(a);
          const double Vj = -f * ref_volume_[j];
          F.noalias() += (Vj * (load_vec<Dim>(p_.position, N, j) - xi)) * g.transpose();
          Fd.noalias() += (Vj * (load_vec<Dim>(p_.velocity, N, j) - vi)) * g.transpose();
        };
        std::size_t q = ref_list_.offset[i];
        if (!lower_ref_.empty()) {  // the lower entries' (s, f), copied in this row's order
          const double* low = &lower_ref_[ref_lower_begin_[i] * 2];
          for (; q < ref_split_[i]; ++q, low += 2) term(ref_list_.index[q], low[0], low[1]);
        }
        for (; q < ref_list_.offset[i + 1]; ++q) {  // the rest from the pair records
          const double* rec = &pair_ref_[ref_entry_pair_[q] * kScalarRecord];
          term(ref_list_.index[q], rec[0], rec[kScalarRecord - 1]);
        }
      } else {
        // The owner's stored g; lower neighbours see it negated: fold the sign into the volume.
        auto gather = [&](std::size_t q0, std::size_t q1, double sign) {
          for (std::size_t q = q0; q < q1; ++q) {
            const std::size_t j = ref_list_.index[q];
            const double* rec = &pair_ref_[ref_entry_pair_[q] * kVectorRecord];
            Vec<Dim> g;
            for (int a = 0; a < Dim; ++a) g(a) = rec[a];
            const double Vj = sign * rec[kVectorRecord - 1] * ref_volume_[j];
            F.noalias() += (Vj * (load_vec<Dim>(p_.position, N, j) - xi)) * g.transpose();
            Fd.noalias() += (Vj * (load_vec<Dim>(p_.velocity, N, j) - vi)) * g.transpose();
          }
        };
        gather(ref_list_.offset[i], ref_split_[i], -1.0);
        gather(ref_split_[i], ref_list_.offset[i + 1], 1.0);
      }
      const Mat<Dim> B = load_mat<Dim>(p_.correction, N, i);
      F = F * B;
      Fd = Fd * B;
    }
    store_mat<Dim>(p_.deformation_gradient, N, i, F);
    const double J = F.determinant();
    // An inverted or collapsed neighbourhood has no velocity gradient: leave L = 0 there (the
    // finite-state check reports the blow-up if it persists).
    const Mat<Dim> L = (std::isfinite(J) && J > 1e-12) ? Mat<Dim>(Fd * F.inverse()) : Mat<Dim>::Zero();
    store_mat<Dim>(p_.velocity_gradient, N, i, L);
    return std::size_t{0};
  };
  then(gradient);
}

// then(owner_pairs, lower_pairs, gather_pairs), the force pass's three per-particle stages:
// owner_pairs(i, q0, q1, out_base, mask, store_slip) computes the pairs of i's owned entries
// [q0, q1) into records out_base[(u & mask) ...]; lower_pairs(a, b, ring, mask) those owned below
// a whose other end lies in [a, b) (ring mode's up-front pairs, no slip stored);
// gather_pairs(i, out_base, mask) sums i's pairs into its force and acceleration.
template <int Dim>
template <class K, class Then>
void Simulation<Dim>::tl_with_pair_stages(const K& kernel, double dt, const Then& then) {
  const std::size_t N = p_.n;
  const double h = opt_.h();
  const double rs2 = std::pow(K::support() * h, 2);
  const double eta2 = opt_.av_eta * opt_.av_eta * h * h;
  const double alpha = opt_.av_alpha, beta = opt_.av_beta, hg = opt_.hourglass_alpha;
  const bool quadratic = opt_.gradient_order == 2;
  double* const slip = hg_slip_.empty() ? nullptr : hg_slip_.data();  // hourglass_yield, plastic bodies
  // 1. Each pair once, by its owner i < j, for the owner's entries [q0, q1): the force on i (j gets
  //    minus it), the hourglass part's coefficient c (force c x_ij on i) and the viscous heating
  //    per unit of the other's mass, into the pair's pair_out_ record.
  //    Records go to out_base[(u & mask) kPairRecord ...]: pair_out_ with mask ~0, or a thread's
  //    ring. A pair met twice (ring mode: the pairs across a thread boundary, by each side) is
  //    computed by the same arithmetic both times; only the owner's side (store_slip) writes
  //    its hourglass slip, which both read before either writes (the barrier below).
  //    Both stages (this and gather_pairs below) are forced inline into each schedule's loops:
  //    g++ 12 kept them out of line (24 and 6 copies in the object), one call per particle with
  //    every captured constant read through the closure. Forced: the force pass on one thread
  //    138-142 against 144-151 ns per particle-step on PySPH's plate, 137-139 against 150-152 on
  //    plate H/dx = 10, 158 against 165-171 at H/dx = 100.
  auto owner_pairs_of = [&](auto record_length, auto unit, std::size_t i, std::size_t q0, std::size_t q1,
                            double* out_base, std::size_t mask, bool store_slip) SPHIMPACT_INLINE {
    constexpr std::size_t S = decltype(record_length)::value;  // kScalarRecord or kVectorRecord
    constexpr bool kUnit = decltype(unit)::value;  // every f_ij of row i is 1: none read, none multiplied
    if (q0 == q1) return;
    const Vec<Dim> xi = load_vec<Dim>(p_.position, N, i), vi = load_vec<Dim>(p_.velocity, N, i);
    const Vec<Dim> Xi = load_vec<Dim>(p_.reference_position, N, i);
    const Mat<Dim> PBi = load_mat<Dim>(tau_B_, N, i);
    const Mat<Dim> Fi = load_mat<Dim>(p_.deformation_gradient, N, i);
    const double V0i = ref_volume_[i], mi = p_.mass[i], rhoi = p_.density[i], ci = p_.sound_speed[i];
    const double Ei = bodies_[p_.body[i]].material.youngs_modulus;
    const double hg_scale = 0.5 * hg * V0i * Ei;
    // Only the yielding springs need these: no extra load or division per particle otherwise.
    const double flow_i = slip ? p_.flow_stress[i] : 0.0, inv_E = slip ? 1.0 / Ei : 0.0;
    for (std::size_t q = q0; q < q1; ++q) {
      const std::size_t j = ref_list_.index[q];
      const std::size_t u = ref_entry_pair_[q];
      const double* rec = &pair_ref_[u * S];
      const double f = kUnit ? 1.0 : rec[S - 1];
      const Vec<Dim> xij = xi - load_vec<Dim>(p_.position, N, j);
      const double r2 = xij.squaredNorm();
      Vec<Dim> force = Vec<Dim>::Zero();
      double c_hg = 0.0, heat = 0.0;
      if (f != 0.0 && r2 != 0.0) {
        const double V0j = ref_volume_[j];
        const Vec<Dim> Xij = Xi - load_vec<Dim>(p_.reference_position, N, j);
        if (S == kVectorRecord && quadratic) {  // f (V0_i P_i omega_ij - V0_j P_j omega_ji); tau_B_ holds P (B = I)
          const double* back = &pair_omega_back_[u * Dim];
          Vec<Dim> wi, wj;
          for (int a = 0; a < Dim; ++a) { wi(a) = f * rec[a]; wj(a) = f * back[a]; }
          force.noalias() = V0i * (PBi * wi) - V0j * (load_mat<Dim>(tau_B_, N, j) * wj);
        } else {  // grad_0 W_ij stored, or rebuilt as s X_ij by the set-up's product
          Vec<Dim> g;
          if constexpr (S == kScalarRecord)
            for (int a = 0; a < Dim; ++a) g(a) = f * (rec[0] * Xij(a));
          else
            for (int a = 0; a < Dim; ++a) g(a) = f * rec[a];
          force.noalias() = (V0i * V0j) * ((PBi + load_mat<Dim>(tau_B_, N, j)) * g);
        }
        const double r = std::sqrt(r2), inv_r = 1.0 / r;  // the pair's one division for r
        // Hourglass: deviation of the pair from the mean affine map of its two ends,
        // delta / r = eps . x_ij / r^2.
        if (hg > 0.0) {
          const Vec<Dim> eps = (Fi + load_mat<Dim>(p_.deformation_gradient, N, j)) * Xij - 2.0 * xij;
          double d = eps.dot(xij);  // d / r^2 = the pair's hourglass strain e, about 2 delta / r
          if (slip) {
            // Elastic-plastic pair spring: |e - s| stays within twice the yield strain of the mean
            // flow stress (0 in elastic bodies: no cap); the excess slips into s, the pair's state.
            const double e_y = (flow_i + p_.flow_stress[j]) * inv_E;
            if (e_y > 0.0) {
              const double e = d * (inv_r * inv_r);
              double s = slip[u];
              if (e - s > e_y) {
                s = e - e_y;
                if (store_slip) slip[u] = s;
              } else if (e - s < -e_y) {
                s = e + e_y;
                if (store_slip) slip[u] = s;
              }
              if (s != 0.0) d = (e - s) * r2;
            }
          }
          c_hg = hg_scale * f * V0j * rec[S - 2] * d * (inv_r * inv_r);
        }
        // Monaghan viscosity on the current geometry, between approaching particles in the support
        // (evaluated for every pair: Pi = 0 for receding ones, cheaper than a branch on it).
        double c_visc = 0.0;
        if (r2 < rs2) {
          const Vec<Dim> vij = vi - load_vec<Dim>(p_.velocity, N, j);
          const double PI = monaghan_viscosity(vij.dot(xij), r2, h, eta2, alpha, beta, ci, p_.sound_speed[j],
                                               rhoi, p_.density[j]);
          const double gw = f * kernel.dW(r, h) * inv_r;  // f grad W = gw x_ij
          c_visc = -mi * p_.mass[j] * PI * gw;
          heat = 0.5 * PI * gw * vij.dot(xij);
        }
        force.noalias() += (c_hg + c_visc) * xij;
      }
      double* out = &out_base[(u & mask) * kPairRecord];
      for (int a = 0; a < Dim; ++a) out[a] = force(a);
      out[kHg] = c_hg;
      out[kF] = heat;
    }
  };
  auto owner_pairs = [&](std::size_t i, std::size_t q0, std::size_t q1, double* out_base, std::size_t mask,
                         bool store_slip) {
    using Scalar = std::integral_constant<std::size_t, kScalarRecord>;
    using Vector = std::integral_constant<std::size_t, kVectorRecord>;
    const bool unit = ref_unit_[i];
    if (ref_record_ == kScalarRecord && unit)
      owner_pairs_of(Scalar{}, std::true_type{}, i, q0, q1, out_base, mask, store_slip);
    else if (ref_record_ == kScalarRecord)
      owner_pairs_of(Scalar{}, std::false_type{}, i, q0, q1, out_base, mask, store_slip);
    else if (unit)
      owner_pairs_of(Vector{}, std::true_type{}, i, q0, q1, out_base, mask, store_slip);
    else
      owner_pairs_of(Vector{}, std::false_type{}, i, q0, q1, out_base, mask, store_slip);
  };
  // 2. Particle i gathers its pairs in its own neighbour order.
  auto gather_pairs = [&](std::size_t i, const double* out_base, std::size_t mask) SPHIMPACT_INLINE {
    const Vec<Dim> xi = load_vec<Dim>(p_.position, N, i);
    Vec<Dim> F = Vec<Dim>::Zero(), Fh = Vec<Dim>::Zero();
    double visc = 0.0;
    auto gather = [&](std::size_t q0, std::size_t q1, double sign) {
      for (std::size_t q = q0; q < q1; ++q) {
        const std::size_t j = ref_list_.index[q];
        const std::size_t u = ref_entry_pair_[q];
        const double* out = &out_base[(u & mask) * kPairRecord];
        for (int a = 0; a < Dim; ++a) F(a) += sign * out[a];
        Fh.noalias() += out[kHg] * (xi - load_vec<Dim>(p_.position, N, j));
        visc += p_.mass[j] * out[kF];
      }
    };
    gather(ref_list_.offset[i], ref_split_[i], -1.0);  // pairs owned by lower neighbours: minus their force
    gather(ref_split_[i], ref_list_.offset[i + 1], 1.0);
    const double inertia = p_.mass[i] + p_.added_mass[i];
    double hg_power = 0.0;  // v is still the half-step velocity: the closing kick comes after
    for (int a = 0; a < Dim; ++a) {
      p_.force[a * N + i] = F(a);
      p_.acceleration[a * N + i] = F(a) / inertia;
      hg_power += p_.velocity[a * N + i] * (hg_force_[a * N + i] + Fh(a));
      hg_force_[a * N + i] = Fh(a);
    }
    hg_power_[i] = hg_power;
    if (dt > 0.0) {
      p_.internal_energy[i] += dt * visc;
      p_.viscous_heat[i] += dt * visc;
    }
  };
  // The pairs owned below a whose other end is in [a, b): owners within ref_reach_ of a, their
  // entries j in [a, b) a contiguous stretch of the ascending owned part of the row.
  auto lower_pairs = [&](std::size_t a, std::size_t b, double* ring, std::size_t mask) {
    const auto first = ref_list_.index.begin();
    for (std::size_t i = a > ref_reach_ ? a - ref_reach_ : 0; i < a; ++i) {
      const auto row0 = first + static_cast<std::ptrdiff_t>(ref_split_[i]);
      const auto row1 = first + static_cast<std::ptrdiff_t>(ref_list_.offset[i + 1]);
      const auto lo = std::lower_bound(row0, row1, static_cast<std::uint32_t>(a));
      const auto hi = std::lower_bound(lo, row1, static_cast<std::uint32_t>(b));
      if (lo != hi) owner_pairs(i, static_cast<std::size_t>(lo - first), static_cast<std::size_t>(hi - first), ring, mask, false);
    }
  };
  then(owner_pairs, lower_pairs, gather_pairs);
}

template <int Dim>
template <class K>
void Simulation<Dim>::tl_forces(const K& kernel, double dt) {
  PhaseTimer timer(times_.forces);
  tl_with_pair_stages(kernel, dt, [&](const auto& owner_pairs, const auto& lower_pairs, const auto& gather_pairs) {
    tl_force_sweeps(owner_pairs, lower_pairs, gather_pairs);
  });
}

// The force pass's schedule, given its stages (tl_with_pair_stages).
template <int Dim>
template <class Owner, class Lower, class Gather>
void Simulation<Dim>::tl_force_sweeps(const Owner& owner_pairs, const Lower& lower_pairs, const Gather& gather_pairs) {
  const std::size_t N = p_.n;
  // While the per-pair records fit in a core's cache (small bodies), one sweep computes every pair
  // and a second gathers them. Beyond that (at 1e5 particles the records are ~30 MB: written in
  // one sweep and read back in the next, they went to memory and back) the pass is blocked so that
  // a record is gathered while it is still in cache: each thread takes a contiguous range [a, b)
  // and, block by block, computes the pairs its particles own and then gathers them. A gather
  // needs every pair (j, i) with j < i: j in the same range was computed in j's block, which comes
  // first; j in an earlier thread's range was computed up front, before the barrier. With
  // pair_out_ that is done by the owner's thread (the pairs a range owns whose other end lies
  // beyond it); with rings (ring_size_ > 0, tl_ring_setup) by the gathering thread itself, into
  // its own ring, while the owner's thread computes them again in its blocks for its own gathers.
  // In every scheme each pair is computed by the same arithmetic whoever computes it, and each
  // particle gathers in its fixed order: the results are bit-identical between them and for any
  // number of threads.
  const bool blocked = ring_size_ > 0 || pairs_beyond_cache(pair_out_.size() / kPairRecord);
  tl_reserve_rings();
  // The two sweeps of small bodies are shared out with stealing (ThreadRange.h): each pair's
  // record and each particle's gather are the same whichever thread computes them, and on this
  // shared machine one core is often slower than the other for a while (another tenant on it).
  // PySPH's plate on two threads, three sets of interleaved runs (24-32 stretches of 2000 steps
  // each): medians 157, 162 and 174 ns per particle-step against 170, 168 and 193 without; the
  // best stretches 148-149 against 147-157. One thread: the same.
  if (!blocked) {
    particle_loop_.reset(0, N, max_threads());
    gather_loop_.reset(0, N, max_threads());
  }
#pragma omp parallel
  {
    const auto [a, b] = thread_range(N);
    if (!blocked) {
      const std::size_t all = ~std::size_t{0};
      particle_loop_.run(kStealChunk, [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) owner_pairs(i, ref_split_[i], ref_list_.offset[i + 1], pair_out_.data(), all, true);
      });
#pragma omp barrier
      gather_loop_.run(kStealChunk, [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) gather_pairs(i, pair_out_.data(), all);
      });
    } else if (ring_size_ > 0) {
      double* const ring = pair_ring_.data() + thread_index() * ring_size_ * kPairRecord;
      const std::size_t mask = ring_size_ - 1;
      lower_pairs(a, b, ring, mask);
#pragma omp barrier
      for (std::size_t k0 = a; k0 < b; k0 += kForceBlock) {
        const std::size_t k1 = std::min(k0 + kForceBlock, b);
        for (std::size_t i = k0; i < k1; ++i) owner_pairs(i, ref_split_[i], ref_list_.offset[i + 1], ring, mask, true);
        for (std::size_t i = k0; i < k1; ++i) gather_pairs(i, ring, mask);
      }
    } else {
      const std::size_t all = ~std::size_t{0};
      // Owned entries are ascending in j: those with j >= b are a suffix of the owned part of a row.
      auto range_end = [&, b = b](std::size_t i) {
        std::size_t q = ref_list_.offset[i + 1];
        while (q > ref_split_[i] && ref_list_.index[q - 1] >= b) --q;
        return q;
      };
      for (std::size_t i = a; i < b; ++i) owner_pairs(i, range_end(i), ref_list_.offset[i + 1], pair_out_.data(), all, true);
#pragma omp barrier
      for (std::size_t k0 = a; k0 < b; k0 += kForceBlock) {
        const std::size_t k1 = std::min(k0 + kForceBlock, b);
        for (std::size_t i = k0; i < k1; ++i) owner_pairs(i, ref_split_[i], range_end(i), pair_out_.data(), all, true);
        for (std::size_t i = k0; i < k1; ++i) gather_pairs(i, pair_out_.data(), all);
      }
    }
  }  // omp parallel
}

template <int Dim>
void Simulation<Dim>::tl_evaluate(double dt) {
  if (!tl_ready_) tl_setup();
  tl_rates(dt);  // gradients are stored per pair: no kernel evaluation here
  with_kernel<Dim>(opt_.kernel, [&](auto k) { tl_forces(k, dt); });
  tl_hourglass_work(dt);
}

// Work of the hourglass forces, trapezoidal in the force with the half-step velocity (as for the
// artificial stress of the UL solver): the gathers' per-particle integrands summed serially, in
// a fixed order (fixed_order_sum), so thread-independent. (Summing three Dim-component arrays
// here and copying the force to an old one was a serial stretch of the step that two threads
// could not share.)
template <int Dim>
void Simulation<Dim>::tl_hourglass_work(double dt) {
  if (!(dt > 0.0)) return;
  hg_work_ += 0.5 * dt * fixed_order_sum(hg_power_.data(), hg_power_.size());
}

// One whole step of a single elastic body in ring mode (tl_fusable) as one wavefront over memory
// (Wavefront.h): the stages of advance's opening loop, tl_rates, tl_forces and the closing loop,
// each particle's in the same order and by the same arithmetic, so the results are those of the
// separate passes bit for bit. The phase timers take thread 0's time in the rate and force stages.
template <int Dim>
void Simulation<Dim>::tl_fused_advance(double dt) {
  const std::size_t N = p_.n;
  const double half = 0.5 * dt, limit = opt_.speed_limit;
  tl_reserve_rings();
  double smax = 0.0, amax = 0.0, over = 0.0;
  bool finite = true;
  double rates_time = 0.0, forces_time = 0.0;
  // The rate stage's inputs come from memory, about 30 arrays of one component each: more
  // sequential streams than the L2 prefetcher follows (it tracks 32). So the stage prefetches
  // them itself, kRateAhead particles ahead (one line of each every 8 particles), with the
  // neighbour rows and owned pair records of that particle (the omega of lower entries lies behind,
  // in pairs read for other rows). Plate H/dx = 100: rates 143-145 against 153-155 ns per
  // particle-step, the step 321-326 against 334-337. A hint only: the results are unchanged.
  constexpr std::size_t kRateAhead = 64;
  std::array<const double*, 64> streams{};  // 3D: 51
  std::size_t n_streams = 0;
  auto add_stream = [&](const std::vector<double>& f, int comps) {
    for (int c = 0; c < comps; ++c) streams[n_streams++] = f.data() + static_cast<std::size_t>(c) * N;
  };
  if (!tl_identity_correction()) add_stream(p_.correction, Dim * Dim);
  add_stream(p_.deformation_gradient, Dim * Dim);
  add_stream(p_.velocity_gradient, Dim * Dim);
  add_stream(tau_B_, Dim * Dim);
  add_stream(p_.deviatoric_stress, Dim == 2 ? 4 : 6);
  for (const std::vector<double>* f : {&p_.density, &p_.thickness_ratio, &p_.internal_energy, &p_.plastic_strain,
                                       &p_.plastic_work, &p_.pressure, &p_.sound_speed, &p_.flow_stress,
                                       &p_.plastic_strain_rate})
    add_stream(*f, 1);
  auto prefetch_rate_inputs = [&](std::size_t i) SPHIMPACT_INLINE {
    if (i + 2 * kRateAhead >= N) return;
    const std::size_t k = i + kRateAhead;
    if ((i & 7) == 0) {
      for (std::size_t s = 0; s < n_streams; ++s) __builtin_prefetch(streams[s] + k, 1, 3);
      __builtin_prefetch(ref_list_.offset.data() + k + kRateAhead, 0, 3);  // read below, a stretch later
      __builtin_prefetch(ref_split_.data() + k + kRateAhead, 0, 3);
    }
    const std::size_t qi = ref_list_.offset[i], qk = ref_list_.offset[k];
    const char* index = reinterpret_cast<const char*>(ref_list_.index.data() + qk);
    const char* pairs = reinterpret_cast<const char*>(ref_entry_pair_.data() + qk);
    for (int l = 0; l < 2; ++l) {  // a row's ~20 four-byte entries: two lines
      __builtin_prefetch(index + 64 * l, 0, 3);
      __builtin_prefetch(pairs + 64 * l, 0, 3);
    }
    // k's owned records follow i's by about half the entries between them (owned = higher half).
    const std::size_t u = ref_entry_pair_[ref_split_[i]] + (qk - qi) / 2;
    const char* rec = reinterpret_cast<const char*>(pair_ref_.data() + u * ref_record_);
    for (int l = 0; l < 5; ++l) __builtin_prefetch(rec + 64 * l, 0, 3);
  };
  with_kernel<Dim>(opt_.kernel, [&](auto kernel) {
    tl_with_gradient([&](const auto& gradient) {
      material_pass(dt, gradient, [&](const Body&, const auto& point) {
        tl_with_pair_stages(kernel, dt, [&](const auto& owner_pairs, const auto& lower_pairs, const auto& gather_pairs) {
#pragma omp parallel reduction(max : smax, amax, over) reduction(&& : finite)
          {
            double* const ring = pair_ring_.data() + thread_index() * ring_size_ * kPairRecord;
            const std::size_t mask = ring_size_ - 1;
            const bool timed = thread_index() == 0;
            auto clocked = [&](double& sink, const auto& work) {
              if (!timed) return work();
              const auto t0 = std::chrono::steady_clock::now();
              work();
              sink += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            };
            auto open = [&](std::size_t i0, std::size_t i1) SPHIMPACT_NOINLINE {
              for (std::size_t i = i0; i < i1; ++i) open_point(i, half, dt);
            };
            auto rate = [&](std::size_t i0, std::size_t i1) SPHIMPACT_NOINLINE {
              clocked(rates_time, [&] {
                for (std::size_t i = i0; i < i1; ++i) {
                  prefetch_rate_inputs(i);
                  point(i);
                }
              });
            };
            auto own = [&](std::size_t i0, std::size_t i1) SPHIMPACT_NOINLINE {
              clocked(forces_time, [&] {
                for (std::size_t i = i0; i < i1; ++i) owner_pairs(i, ref_split_[i], ref_list_.offset[i + 1], ring, mask, true);
              });
            };
            auto lower = [&](std::size_t a, std::size_t b) SPHIMPACT_NOINLINE {
              clocked(forces_time, [&] { lower_pairs(a, b, ring, mask); });
            };
            auto gather = [&](std::size_t i0, std::size_t i1) SPHIMPACT_NOINLINE {
              clocked(forces_time, [&] {
                for (std::size_t i = i0; i < i1; ++i) gather_pairs(i, ring, mask);
              });
            };
            auto close = [&](std::size_t i0, std::size_t i1) SPHIMPACT_NOINLINE {
              for (std::size_t i = i0; i < i1; ++i) {
                kick_point(i, half);
                measure_point(i, limit, smax, amax, over, finite);
              }
            };
            wavefront_step(N, ref_reach_, kForceBlock, open, rate, own, lower, gather, close);
          }
        });
        return std::size_t{0};
      });
    });
  });
  times_.rates += rates_time;
  times_.forces += forces_time;
  tl_hourglass_work(dt);
  motion_ = MotionStats{smax, amax, over, finite};
  ++n_fused_steps_;
}

// The rest of Simulation<Dim> is instantiated in Simulation.cpp; the member templates above are
// instantiated through tl_evaluate.
template void Simulation<2>::tl_setup();
template void Simulation<3>::tl_setup();
template void Simulation<2>::tl_evaluate(double);
template void Simulation<3>::tl_evaluate(double);
template void Simulation<2>::tl_pair_factors();
template void Simulation<2>::tl_fused_advance(double);
template void Simulation<3>::tl_fused_advance(double);
template void Simulation<3>::tl_pair_factors();

}  // namespace sphimpact
