#pragma once
// The nonlocal state of a fracturing run (internal to the solver; total-Lagrangian, whose reference
// configuration the fixed weights are taken on): per step, after each particle's local inputs
// (BondLaw.h's particle_failure_inputs), the averaged state its bonds' onset reads.
//   plastic_strain, johnson_cook  the scalar state itself is averaged (eps_p, or the local damage
//                                 D; its increments average alike, the weights being fixed);
//   principal_stress, principal_strain  the Cauchy stress (or F) is averaged as a tensor, and a
//                                 bond's onset reads the normal stress (stretch) of the mean of its
//                                 ends' averages, as the local criterion reads their local states.
// The particle's indicator bound becomes the average of its neighbours' local indicators, which
// bounds the averaged criterion (a weighted mean of convex functions bounds the function of the
// mean), so the tensors are averaged only where a bond may fail: at particles whose bound reaches
// 1 and at their bond partners.
#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphimpact/distributed/Domain.h"
#include "sphimpact/fracture/FailureCriteria.h"
#include "sphimpact/fracture/NonlocalAverage.h"
#include "sphimpact/neighbours/CellList.h"
#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/SolverContext.h"

namespace sphimpact::detail {

template <int Dim>
struct NonlocalFailure {
  NonlocalAverage<Dim> average;
  std::vector<double> state;            // per particle: the averaged eps_p or D (state criteria)
  std::vector<Eigen::Matrix3d> tensor;  // per particle: the averaged Cauchy stress or F, where needed
  std::vector<double> local;            // scratch: the local indicators
  std::vector<std::uint8_t> needed;     // scratch: whether the tensor is averaged at the particle

  /// Weights of the bodies' nonlocal radii on the reference configuration (inactive if none has one).
  void setup(const SolverContext<Dim>& c) {
    const ParticleStore<Dim>& p = c.p;
    std::vector<double> radius, volume(p.n, 0.0);
    bool any = false;
    for (const Body& b : c.bodies) {
      const FailureParameters& f = b.material.failure;
      radius.push_back(f.active() ? f.nonlocal_radius : 0.0);
      any = any || radius.back() > 0.0;
      for (std::size_t i = b.begin; i < b.end; ++i) volume[i] = p.mass[i] / b.material.density;
    }
    average.setup(p.reference_position, any ? p.n : 0, volume.data(), p.body.data(), any ? radius : std::vector<double>{});
    if (!any) return;
    state.assign(p.n, 0.0);
    tensor.assign(p.n, Eigen::Matrix3d::Zero());
    local.assign(p.n, 0.0);
    needed.assign(p.n, 0);
  }
  bool active() const { return average.active(); }
  bool averages(std::size_t i) const { return average.averages(i); }

  /// The averaged state of this step, and each averaging particle's indicator bound (indicator
  /// holds the local indicators on entry). bonds: the bond partners of each particle. On ranks
  /// (c.domain), of its own particles, whose rows hold only its own and its ghosts (checked at
  /// the partition), the ghosts' averages then received from their owners.
  void update(const SolverContext<Dim>& c, std::vector<double>& indicator, const NeighbourList& bonds) {
    const ParticleStore<Dim>& p = c.p;
    const std::size_t N = p.n;
    const std::int64_t LO = static_cast<std::int64_t>(c.owned_begin()), HI = static_cast<std::int64_t>(c.owned_end());
    local = indicator;
    bool tensors = false;
#pragma omp parallel for schedule(static) reduction(|| : tensors)
    for (std::int64_t ii = LO; ii < HI; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      if (!averages(i)) continue;
      const FailureParameters& f = c.bodies[p.body[i]].material.failure;
      if (f.kind == FailureKind::PlasticStrain || f.kind == FailureKind::JohnsonCook) {
        const bool plastic = f.kind == FailureKind::PlasticStrain;
        state[i] = average.average(plastic ? p.plastic_strain.data() : p.johnson_cook_damage.data(), i);
        FailurePoint s;
        (plastic ? s.plastic_strain : s.johnson_cook_damage) = state[i];
        indicator[i] = failure_indicator(f, s);
      } else {
        indicator[i] = average.average(local.data(), i);
        tensors = true;
      }
    }
    if (c.domain) {  // the ghosts' averages, and whether any rank averages a tensor
      FieldRef fields[] = {{state.data(), 1}, {indicator.data(), 1}};
      c.domain->exchange(4, fields, 2);
      double any = tensors ? 1.0 : 0.0;
      c.domain->max(&any, 1);
      tensors = any != 0.0;
    }
    if (!tensors) return;
#pragma omp parallel for schedule(static)
    for (std::int64_t ii = LO; ii < HI; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      bool need = averages(i) && indicator[i] >= 1.0;
      for (std::size_t q = bonds.offset[i]; q < bonds.offset[i + 1] && averages(i) && !need; ++q)
        need = indicator[bonds.index[q]] >= 1.0;
      needed[i] = need ? 1 : 0;
    }
#pragma omp parallel for schedule(static)
    for (std::int64_t ii = LO; ii < HI; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      if (!needed[i]) continue;
      if (c.bodies[p.body[i]].material.failure.kind == FailureKind::PrincipalStress)
        tensor[i] = average.average_tensor(i, [&](std::size_t j) {
          return cauchy_stress(load_sym<Dim>(p.deviatoric_stress, N, j), p.pressure[j]);
        });
      else
        tensor[i] = average.average_tensor(i, [&](std::size_t j) {
          Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
          F.topLeftCorner<Dim, Dim>() = load_mat<Dim>(p.deformation_gradient, N, j);
          return F;
        });
    }
    if (c.domain) {
      FieldRef fields[] = {{tensor.data()->data(), 9, 9}};  // each particle's 3x3, item-major
      c.domain->exchange(5, fields, 1);
    }
  }
};

}  // namespace sphimpact::detail
