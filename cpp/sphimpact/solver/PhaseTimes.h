#pragma once
// Wall time spent in each phase of the time step, accumulated over the run, so that a benchmark can
// say where the time goes (in particular the neighbour-search share) without a profiler. About ten
// clock reads per step: negligible against the step.
#include <chrono>

namespace sphimpact {

struct PhaseTimes {
  double neighbour_search = 0.0;  // s: cell lists (current and, total-Lagrangian, reference) and pair data
  double rates = 0.0;             // s: per particle the velocity gradient (pass 1: correction and L, or F,
                                  //    Fdot and L) and the constitutive update (stress, EOS, plasticity)
  double forces = 0.0;            // s: pass 2 (stress, viscosity, artificial stress or hourglass) + contact
  double damage = 0.0;             // s: pair damage of failure criteria (TotalLagrangianDamage.cpp)
  double exchange = 0.0;           // s: on ranks, the ghosts' fields from their owners (distributed/)
  double total = 0.0;             // s: whole steps (the rest is time step, integration, energy sums)
};

/// Adds the wall time of its scope to a PhaseTimes member.
class PhaseTimer {
 public:
  explicit PhaseTimer(double& sink) : sink_(sink), start_(std::chrono::steady_clock::now()) {}
  ~PhaseTimer() { sink_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  double& sink_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace sphimpact
