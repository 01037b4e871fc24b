// Solver invariants: exact linear gradients, momentum conservation, pair factors across rebuilds,
// bit-identical results for 1 and 2 threads, and the fixed-order sum of per-particle terms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "sphimpact/solver/FieldAccess.h"
#include "sphimpact/solver/Simulation.h"

using namespace sphimpact;

namespace {

MaterialParameters rubber() {
  MaterialParameters m;
  m.density = 1000; m.youngs_modulus = 2e6; m.poisson_ratio = 0.3975;
  return m;
}

template <int Dim>
std::vector<double> block(int n, double dx, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<double> x;
  const int nz = Dim == 3 ? n : 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        x.push_back((i + 0.5) * dx + u(rng) * dx);
        x.push_back((j + 0.5) * dx + u(rng) * dx);
        if (Dim == 3) x.push_back((k + 0.5) * dx + u(rng) * dx);
      }
  return x;
}

template <int Dim>
Simulation<Dim> free_body(double jitter, unsigned seed, int n = 12,
                          Formulation form = Formulation::UpdatedLagrangian) {
  SolverOptions o;
  o.spacing = 0.01;
  o.as_epsilon = 0.0;
  o.formulation = form;
  Simulation<Dim> sim(o);
  auto x = block<Dim>(n, 0.01, jitter, seed);
  const std::size_t np = x.size() / Dim;
  std::mt19937 rng(seed + 1);
  std::normal_distribution<double> g(0.0, 0.5);
  std::vector<double> v(x.size());
  for (double& c : v) c = g(rng);
  sim.add_body("block", np, x.data(), nullptr, v.data(), nullptr, rubber());
  return sim;
}

template <int Dim>
std::vector<double> momentum(const Simulation<Dim>& sim) {
  const auto& p = sim.particles();
  std::vector<double> P(Dim + (Dim == 2 ? 1 : 3), 0.0);
  for (std::size_t i = 0; i < p.n; ++i) {
    double x[3] = {0, 0, 0}, v[3] = {0, 0, 0};
    for (int a = 0; a < Dim; ++a) { x[a] = p.position[a * p.n + i]; v[a] = p.velocity[a * p.n + i]; P[a] += p.mass[i] * v[a]; }
    if (Dim == 2) P[2] += p.mass[i] * (x[0] * v[1] - x[1] * v[0]);
    else {
      P[3] += p.mass[i] * (x[1] * v[2] - x[2] * v[1]);
      P[4] += p.mass[i] * (x[2] * v[0] - x[0] * v[2]);
      P[5] += p.mass[i] * (x[0] * v[1] - x[1] * v[0]);
    }
  }
  return P;
}

}  // namespace

TEST(Solver, CorrectedGradientOfALinearFieldIsExact) {
  // v = A x on a jittered lattice, free surfaces included: L_i = A at every particle.
  SolverOptions o;
  o.formulation = Formulation::UpdatedLagrangian;
  o.spacing = 0.01;
  Simulation<2> sim(o);
  auto x = block<2>(10, 0.01, 0.2, 7);
  const std::size_t n = x.size() / 2;
  const double A[2][2] = {{0.3, -1.2}, {0.7, 0.25}};
  std::vector<double> v(x.size());
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 2; ++a) v[i * 2 + a] = A[a][0] * x[i * 2] + A[a][1] * x[i * 2 + 1];
  sim.add_body("b", n, x.data(), nullptr, v.data(), nullptr, rubber());
  sim.refresh();
  const auto& p = sim.particles();
  EXPECT_EQ(sim.correction_fallbacks(), 0u);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) EXPECT_NEAR(p.velocity_gradient[(a * 2 + b) * n + i], A[a][b], 1e-12);
}

TEST(Solver, UncorrectedGradientIsNotExactAtTheSurface) {
  // The same field without correction: the kernel deficiency shows at free surfaces.
  SolverOptions o;
  o.formulation = Formulation::UpdatedLagrangian;
  o.spacing = 0.01;
  o.kernel_correction = false;
  Simulation<2> sim(o);
  auto x = block<2>(10, 0.01, 0.0, 7);
  const std::size_t n = x.size() / 2;
  std::vector<double> v(x.size());
  for (std::size_t i = 0; i < n; ++i) { v[i * 2] = x[i * 2]; v[i * 2 + 1] = 0; }
  sim.add_body("b", n, x.data(), nullptr, v.data(), nullptr, rubber());
  sim.refresh();
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(sim.particles().velocity_gradient[i] - 1.0));
  EXPECT_GT(worst, 0.1);
}

template <int Dim>
void check_momentum(Formulation form = Formulation::UpdatedLagrangian) {
  auto sim = free_body<Dim>(0.1, 11, Dim == 2 ? 14 : 7, form);
  sim.refresh();
  const auto P0 = momentum(sim);
  sim.steps(200);
  const auto P1 = momentum(sim);
  double scale_p = 0, scale_l = 0;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.n; ++i) { scale_p += p.mass[i] * 0.5; scale_l += p.mass[i] * 0.5 * 0.14; }
  for (int a = 0; a < Dim; ++a) EXPECT_NEAR(P1[a], P0[a], 1e-13 * scale_p) << "linear momentum " << a;
  for (std::size_t a = Dim; a < P0.size(); ++a) EXPECT_NEAR(P1[a], P0[a], 1e-12 * scale_l) << "angular momentum " << a;
  EXPECT_EQ(sim.correction_fallbacks(), 0u);
}

TEST(Solver, MomentumConserved2D) { check_momentum<2>(); }
TEST(Solver, MomentumConserved3D) { check_momentum<3>(); }
TEST(TotalLagrangian, MomentumConserved2D) { check_momentum<2>(Formulation::TotalLagrangian); }
TEST(TotalLagrangian, MomentumConserved3D) { check_momentum<3>(Formulation::TotalLagrangian); }

TEST(TotalLagrangian, DeformationGradientOfAnAffineMapIsExact) {
  // Particles of a jittered block moved to x = A X + c: F_i = A at every particle, surfaces
  // included (corrected reference gradients), and L = Fdot F^-1 for v = Adot X.
  SolverOptions o;
  o.spacing = 0.01;
  o.formulation = Formulation::TotalLagrangian;
  Simulation<2> sim(o);
  auto X = block<2>(10, 0.01, 0.2, 3);
  const std::size_t n = X.size() / 2;
  const double A[2][2] = {{1.02, 0.15}, {-0.05, 0.97}}, Ad[2][2] = {{0.4, -0.3}, {0.2, 0.1}};
  std::vector<double> v(X.size());
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 2; ++a) v[i * 2 + a] = Ad[a][0] * X[i * 2] + Ad[a][1] * X[i * 2 + 1];
  sim.add_body("b", n, X.data(), nullptr, v.data(), nullptr, rubber());
  auto& p = sim.particles();
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 2; ++a)
      p.position[a * n + i] = A[a][0] * X[i * 2] + A[a][1] * X[i * 2 + 1] + 0.3;
  sim.state_modified();
  sim.refresh();
  Eigen::Matrix2d Am, Adm;
  Am << A[0][0], A[0][1], A[1][0], A[1][1];
  Adm << Ad[0][0], Ad[0][1], Ad[1][0], Ad[1][1];
  const Eigen::Matrix2d Lx = Adm * Am.inverse();
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        EXPECT_NEAR(p.deformation_gradient[(a * 2 + b) * n + i], A[a][b], 1e-12);
        EXPECT_NEAR(p.velocity_gradient[(a * 2 + b) * n + i], Lx(a, b), 1e-12);
      }
}

TEST(TotalLagrangian, HourglassForceActsOnlyOnDeviationsFromTheAffineMap) {
  // Stress stays zero here (a hypoelastic body that is moved, not deformed, by a rate): the only
  // force is the hourglass penalty. For x = A X it is round-off; for one particle pushed off the
  // affine map by 1e-3 dx it pulls that particle back.
  SolverOptions o;
  o.spacing = 0.01;
  o.formulation = Formulation::TotalLagrangian;
  o.hourglass_alpha = 10.0;
  auto X = block<2>(8, 0.01, 0.0, 1);
  const std::size_t n = X.size() / 2, k = 3 * 8 + 4;  // an interior particle
  auto forces = [&](double push) {
    Simulation<2> sim(o);
    sim.add_body("b", n, X.data(), nullptr, nullptr, nullptr, rubber());
    auto& p = sim.particles();
    for (std::size_t i = 0; i < n; ++i) p.position[i] *= 1.001;  // uniform stretch along x
    p.position[n + k] += push;
    sim.state_modified();
    sim.refresh();  // re-sorts the storage: find particle k by its id
    std::size_t s = 0;
    while (p.id[s] != static_cast<std::int64_t>(k)) ++s;
    return std::make_pair(p.force, s);
  };
  const auto [affine, s0] = forces(0.0);
  const auto [pushed, s] = forces(1e-5);
  double worst = 0;
  for (double f : affine) worst = std::max(worst, std::abs(f));
  EXPECT_LT(pushed[n + s], 0.0);  // pulled back down
  EXPECT_LT(worst, 1e-6 * std::abs(pushed[n + s]));
}

TEST(TotalLagrangian, HourglassSpringOfAPlasticBodyYieldsAtTheFlowStress) {
  // As above (stress zero: only the hourglass force acts), in a J2 body of yield strain 1e-3. A
  // push of 2e-6 m (2e-4 of the spacing) stays elastic: the same bits with and without
  // hourglass_yield. A push of 2e-4 m (2e-2, 20 yield strains) slips: the force it meets grows
  // far less than the 100x of the elastic penalty.
  MaterialParameters m = rubber();
  m.strength.kind = StrengthKind::J2;
  m.strength.yield_stress = 2e3;  // Pa: E = 2 MPa, yield strain 1e-3
  auto X = block<2>(8, 0.01, 0.0, 1);
  const std::size_t n = X.size() / 2, k = 3 * 8 + 4;
  auto force_on_k = [&](double push, bool yield) {
    SolverOptions o;
    o.spacing = 0.01;
    o.formulation = Formulation::TotalLagrangian;
    o.hourglass_alpha = 1.0;
    o.hourglass_yield = yield;
    Simulation<2> sim(o);
    sim.add_body("b", n, X.data(), nullptr, nullptr, nullptr, m);
    auto& p = sim.particles();
    p.position[n + k] += push;
    sim.state_modified();
    sim.refresh();
    std::size_t s = 0;
    while (p.id[s] != static_cast<std::int64_t>(k)) ++s;
    return p.force[n + s];
  };
  const double small_on = force_on_k(2e-6, true), small_off = force_on_k(2e-6, false);
  EXPECT_EQ(small_on, small_off);
  EXPECT_LT(small_on, 0.0);  // pulled back
  const double big_on = force_on_k(2e-4, true), big_off = force_on_k(2e-4, false);
  EXPECT_NEAR(big_off / small_off, 100.0, 1.0);  // the elastic penalty: linear
  EXPECT_LT(big_on, 0.0);
  EXPECT_LT(big_on / small_on, 10.0);  // capped: the pairs' springs yield at 1e-3
}

namespace {
// Relative drift of kinetic + internal energy (viscous heat included) of a free block started in a
// smooth stretching-and-shearing motion, after 0.02 s (about ten wave transits).
double block_energy_drift(double cfl, double alpha, double beta, bool axisymmetric = false) {
  SolverOptions o;
  o.spacing = 0.01;
  o.cfl = cfl;
  o.av_alpha = alpha;
  o.av_beta = beta;
  o.formulation = Formulation::UpdatedLagrangian;  // the planar block; the rings below are total-Lagrangian
  if (axisymmetric) {  // a block of rings, its inner edge a spacing off the axis
    o.as_epsilon = 0.0;
    o.formulation = Formulation::TotalLagrangian;
    o.geometry = Geometry::Axisymmetric;
  }
  Simulation<2> sim(o);
  auto x = block<2>(14, 0.01, 0.0, 3);
  const std::size_t n = x.size() / 2;
  std::vector<double> v(x.size());
  for (std::size_t i = 0; i < n; ++i) {
    v[i * 2] = 0.5 * std::sin(kPi * x[i * 2] / 0.14);
    v[i * 2 + 1] = 0.3 * std::cos(kPi * x[i * 2] / 0.14) * std::sin(kPi * x[i * 2 + 1] / 0.14);
    if (axisymmetric) x[i * 2] += 0.01;
  }
  sim.add_body("block", n, x.data(), nullptr, v.data(), nullptr, rubber());
  sim.refresh();
  const double E0 = sim.energies().total();
  sim.advance_to(0.02, 1000000);
  if (alpha > 0) {
    EXPECT_GT(sim.energies().viscous_heat, 1e-3 * E0);
  }
  return std::abs(sim.energies().total() - E0) / E0;
}
}  // namespace

TEST(Solver, EnergyConservedAndConvergesWithTheTimeStep) {
  // Kinetic + internal - artificial-stress work: without viscosity the drift is a pure
  // time-integration error and must shrink at least two-fold when dt is halved.
  const double coarse = block_energy_drift(0.3, 0.0, 0.0), fine = block_energy_drift(0.15, 0.0, 0.0);
  std::printf("energy drift without viscosity: cfl 0.3 -> %.3e, cfl 0.15 -> %.3e\n", coarse, fine);
  EXPECT_LT(coarse, 2e-3);
  EXPECT_LT(fine, 0.5 * coarse);
}

TEST(Solver, EnergyConservedWithViscousHeating) {
  // With the Monaghan viscosity on, its heat goes into the internal energy and the sum still holds.
  const double d = block_energy_drift(0.3, 1.0, 1.0);
  std::printf("energy drift with viscosity: %.3e\n", d);
  EXPECT_LT(d, 1e-3);
}

TEST(Solver, PairFactorSurvivesRebuildAndScalesInteraction) {
  auto sim = free_body<2>(0.0, 5);
  sim.refresh();
  const auto& p = sim.particles();
  const std::int64_t a = p.id[0], b = p.id[1];
  sim.set_pair_factor(a, b, 0.25);
  sim.rebuild_neighbours();
  sim.steps(10);
  sim.rebuild_neighbours();
  EXPECT_DOUBLE_EQ(sim.pair_factor(a, b), 0.25);
  EXPECT_DOUBLE_EQ(sim.pair_factor(a, p.id[2]), 1.0);
}

void check_bit_identical(Formulation form) {
#ifdef _OPENMP
  auto run = [form](int threads) {
    omp_set_num_threads(threads);
    auto sim = free_body<2>(0.1, 9, 20, form);
    sim.steps(100);
    return sim.particles().position;
  };
  const auto one = run(1), two = run(2);
  omp_set_num_threads(omp_get_num_procs());
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], two[i]) << "at " << i;
#else
  (void)form;
  GTEST_SKIP() << "built without OpenMP";
#endif
}
TEST(Solver, BitIdenticalForOneAndTwoThreads) { check_bit_identical(Formulation::UpdatedLagrangian); }
TEST(TotalLagrangian, BitIdenticalForOneAndTwoThreads) { check_bit_identical(Formulation::TotalLagrangian); }

TEST(Solver, InstabilityIsDiagnosed) {
  SolverOptions o;
  o.formulation = Formulation::UpdatedLagrangian;
  o.spacing = 0.01;
  o.fixed_dt = 3e-3;  // about 15 times the stable step: the run must blow up and say so
  Simulation<2> sim(o);
  auto x = block<2>(6, 0.01, 0.1, 1);
  std::mt19937 rng(2);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> v(x.size());
  for (double& c : v) c = g(rng);
  sim.add_body("b", x.size() / 2, x.data(), nullptr, v.data(), nullptr, rubber());
  EXPECT_THROW(sim.steps(500), InstabilityError);
}

// fixed_order_sum (the hourglass work's sum): every element counted once, whatever n mod 8 (exact
// sums of integers for n = 0..50), and as accurate as a running sum (random signs and magnitudes
// against a long-double reference).
TEST(FixedOrderSum, CountsEveryElementOnceAndStaysAccurate) {
  for (std::size_t n = 0; n <= 50; ++n) {
    std::vector<double> p(n);
    for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<double>(i + 1);
    EXPECT_EQ(detail::fixed_order_sum(p.data(), n), static_cast<double>(n * (n + 1) / 2)) << "n = " << n;
  }
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-20, 20);
  std::vector<double> p(1001);
  long double exact = 0.0L, magnitude = 0.0L;
  for (double& v : p) {
    v = std::ldexp(mantissa(rng), exponent(rng));
    exact += v;
    magnitude += std::fabs(v);
  }
  EXPECT_LE(std::fabs(static_cast<long double>(detail::fixed_order_sum(p.data(), p.size())) - exact),
            1e-13L * magnitude);
}

namespace {

// A jittered elastic block of rings in the meridian plane, its inner edge a spacing off the axis,
// with random velocities (axisymmetric, total-Lagrangian).
Simulation<2> ring_block(unsigned seed) {
  SolverOptions o;
  o.spacing = 0.01;
  o.as_epsilon = 0.0;
  o.formulation = Formulation::TotalLagrangian;
  o.geometry = Geometry::Axisymmetric;
  Simulation<2> sim(o);
  auto x = block<2>(12, 0.01, 0.1, seed);
  for (std::size_t i = 0; i < x.size(); i += 2) x[i] += 0.01;
  std::mt19937 rng(seed + 1);
  std::normal_distribution<double> g(0.0, 0.5);
  std::vector<double> v(x.size());
  for (double& c : v) c = g(rng);
  sim.add_body("rings", x.size() / 2, x.data(), nullptr, v.data(), nullptr, rubber());
  return sim;
}

}  // namespace

TEST(Axisymmetric, MassesArePerRadian) {
  auto sim = ring_block(3);
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.n; ++i) EXPECT_DOUBLE_EQ(p.mass[i], 1000.0 * 0.01 * 0.01 * p.position[i]);
}

TEST(Axisymmetric, AxialMomentumIsExact) {
  // The pair forces are antisymmetric and the hoop force is radial: the axial momentum is exact.
  // Radial momentum is not conserved (the hoop stress pulls every ring towards the axis).
  auto sim = ring_block(5);
  sim.refresh();
  const double Pz0 = momentum(sim)[1];
  sim.steps(300);
  double scale = 0.0;
  for (std::size_t i = 0; i < sim.particles().n; ++i) scale += sim.particles().mass[i] * 0.5;
  EXPECT_NEAR(momentum(sim)[1], Pz0, 1e-13 * scale);
  EXPECT_EQ(sim.correction_fallbacks(), 0u);
}

TEST(Axisymmetric, EnergyConservedAndConvergesWithTheTimeStep) {
  // The hoop work enters the internal energy through the stress power and the hoop force does the
  // same work on the motion: the sum holds, with and without the viscosity's heat.
  const double coarse = block_energy_drift(0.3, 0.0, 0.0, true), fine = block_energy_drift(0.15, 0.0, 0.0, true);
  const double viscous = block_energy_drift(0.3, 1.0, 1.0, true);
  std::printf("axisymmetric energy drift: cfl 0.3 -> %.3e, cfl 0.15 -> %.3e, viscous %.3e\n", coarse, fine,
              viscous);
  EXPECT_LT(coarse, 3e-3);
  EXPECT_LT(fine, 0.5 * coarse);
  EXPECT_LT(viscous, 3e-3);
}

TEST(Axisymmetric, RefusesTheAxisAndOtherSchemes) {
  SolverOptions o;
  o.spacing = 0.01;
  o.geometry = Geometry::Axisymmetric;
  o.formulation = Formulation::UpdatedLagrangian;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.formulation = Formulation::TotalLagrangian;
  EXPECT_NO_THROW(o.validate());
  EXPECT_THROW(Simulation<3>{o}, std::invalid_argument);
  Simulation<2> sim(o);
  const double on_axis[2] = {0.0, 0.0};
  EXPECT_THROW(sim.add_body("b", 1, on_axis, nullptr, nullptr, nullptr, rubber()), std::invalid_argument);
}
