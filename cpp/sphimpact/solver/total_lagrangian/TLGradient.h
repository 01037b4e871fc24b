#pragma once
// The total-Lagrangian rates pass's gather (internal to the solver; included by
// TotalLagrangian.cpp and TLFusedStep.cpp): per particle F and Fdot from the reference pairs, and
// L = Fdot F^-1, handed to the material pass as its gradient(i).
#include <Eigen/Dense>
#include <cmath>

#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/total_lagrangian/TotalLagrangian.h"

namespace sphimpact {

// then(gradient), gradient(i) storing particle i's F and L = Fdot F^-1 (returns 0: no fallback).
template <int Dim>
template <class Then>
void TotalLagrangian<Dim>::with_gradient(SolverContext<Dim>& c, const Then& then) const {
  using detail::load_mat;
  using detail::load_vec;
  using detail::store_mat;
  using Vec = detail::Vec<Dim>;
  using Mat = detail::Mat<Dim>;
  constexpr std::size_t kScalarRecord = PairStore<Dim>::kScalarRecord, kVectorRecord = PairStore<Dim>::kVectorRecord;
  ParticleStore<Dim>& p = c.p;
  const std::size_t N = p.n;
  const bool quadratic = c.opt.gradient_order == 2;
  const NeighbourList& list = pairs_.list();
  const std::vector<std::size_t>& split = pairs_.splits();
  const std::vector<std::uint32_t>& pair_of = pairs_.entry_pairs();
  const double* const records = pairs_.records();
  const double* const omega_back = pairs_.omega_back().data();
  const bool scalar_records = pairs_.scalar_records(), lower_copy = pairs_.has_lower_copy();
  // No pair broken: order 2 reads no f from the pair records (x 1 is exact: same bits). The
  // lower-entry copy keeps its f beside omega, in the same cache line, and still reads it.
  const bool unit = pairs_.all_unit();
  auto gradient = [&](std::size_t i) -> std::size_t {
    const Vec xi = load_vec<Dim>(p.position, N, i), vi = load_vec<Dim>(p.velocity, N, i);
    Mat F = Mat::Zero(), Fd = Mat::Zero();
    if (quadratic) {
      // omega of this end of each pair: the owner's slot for owned entries, the other for lower
      // ones. Inline by force: called from two loops, g++ kept it out of line otherwise.
      auto gather = [&](std::size_t q0, std::size_t q1, bool owned) SPHIMPACT_INLINE {
        for (std::size_t q = q0; q < q1; ++q) {
          const std::size_t j = list.index[q];
          const std::size_t u = pair_of[q];
          const double f = unit ? 1.0 : records[u * kVectorRecord + kVectorRecord - 1];
          const double* om = owned ? &records[u * kVectorRecord] : &omega_back[u * Dim];
          Vec w;
          for (int a = 0; a < Dim; ++a) w(a) = f * om[a];
          F.noalias() += (load_vec<Dim>(p.position, N, j) - xi) * w.transpose();
          Fd.noalias() += (load_vec<Dim>(p.velocity, N, j) - vi) * w.transpose();
        }
      };
      if (!lower_copy) {
        gather(list.offset[i], split[i], false);  // omega_ij of the other end of j's pair
      } else {  // the same (omega, f), copied in this row's order
        const double* low = pairs_.lower(i);
        for (std::size_t q = list.offset[i]; q < split[i]; ++q, low += Dim + 1) {
          const std::size_t j = list.index[q];
          Vec w;
          for (int a = 0; a < Dim; ++a) w(a) = low[Dim] * low[a];
          F.noalias() += (load_vec<Dim>(p.position, N, j) - xi) * w.transpose();
          Fd.noalias() += (load_vec<Dim>(p.velocity, N, j) - vi) * w.transpose();
        }
      }
      gather(split[i], list.offset[i + 1], true);
    } else {
      if (scalar_records) {
        // Seen from i, the pair's gradient is s (X_i - X_j) whichever end owns it: taken here as
        // s (X_j - X_i) with the volume negated. Negations are exact, so each term has the bits
        // of the stored g = s X_oj (o the owner) times the signed volume of the branch below.
        const Vec Xi = load_vec<Dim>(p.reference_position, N, i);
        auto term = [&](std::size_t j, double sr, double f) SPHIMPACT_INLINE {
          const Vec Xji = load_vec<Dim>(p.reference_position, N, j) - Xi;
          Vec g;
          for (int a = 0; a < Dim; ++a) g(a) = sr * Xji(a);
          const double Vj = -f * ref_volume_[j];
          F.noalias() += (Vj * (load_vec<Dim>(p.position, N, j) - xi)) * g.transpose();
          Fd.noalias() += (Vj * (load_vec<Dim>(p.velocity, N, j) - vi)) * g.transpose();
        };
        std::size_t q = list.offset[i];
        if (lower_copy) {  // the lower entries' (s, f), copied in this row's order
          const double* low = pairs_.lower(i);
          for (; q < split[i]; ++q, low += 2) term(list.index[q], low[0], low[1]);
        }
        for (; q < list.offset[i + 1]; ++q) {  // the rest from the pair records
          const double* rec = &records[pair_of[q] * kScalarRecord];
          term(list.index[q], rec[0], rec[kScalarRecord - 1]);
        }
      } else {
        // The owner's stored g; lower neighbours see it negated: fold the sign into the volume.
        auto gather = [&](std::size_t q0, std::size_t q1, double sign) {
          for (std::size_t q = q0; q < q1; ++q) {
            const std::size_t j = list.index[q];
            const double* rec = &records[pair_of[q] * kVectorRecord];
            Vec g;
            for (int a = 0; a < Dim; ++a) g(a) = rec[a];
            const double Vj = sign * rec[kVectorRecord - 1] * ref_volume_[j];
            F.noalias() += (Vj * (load_vec<Dim>(p.position, N, j) - xi)) * g.transpose();
            Fd.noalias() += (Vj * (load_vec<Dim>(p.velocity, N, j) - vi)) * g.transpose();
          }
        };
        gather(list.offset[i], split[i], -1.0);
        gather(split[i], list.offset[i + 1], 1.0);
      }
      const Mat B = load_mat<Dim>(p.correction, N, i);
      F = F * B;
      Fd = Fd * B;
    }
    store_mat<Dim>(p.deformation_gradient, N, i, F);
    const double J = F.determinant();
    // An inverted or collapsed neighbourhood has no velocity gradient: leave L = 0 there (the
    // finite-state check reports the blow-up if it persists).
    const Mat L = (std::isfinite(J) && J > 1e-12) ? Mat(Fd * F.inverse()) : Mat::Zero();
    store_mat<Dim>(p.velocity_gradient, N, i, L);
    return std::size_t{0};
  };
  then(gradient);
}

}  // namespace sphimpact
