// The fibre beam: section law, static and dynamic elastic cantilever against beam theory, energy.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "sphimpact/beam/FibreBeam.h"

#include "StrengthFixtures.h"

using namespace sphimpact;
using sphimpact::test::j2;

namespace {


// Aluminium cantilever of the parkes case: L 0.1 m, b = H = 0.01 m.
BeamParameters aluminium(int elements, int fibres) {
  BeamParameters p;
  p.length = 0.1; p.width = 0.01; p.depth = 0.01;
  p.density = 2700.0; p.youngs_modulus = 70e9; p.shear_modulus = 70e9 / (2.0 * 1.33);
  p.elements = elements; p.fibres = fibres;
  return p;
}

// Moment of a section (layout) driven through a curvature history, eps0 = 0, fibre by fibre.
struct Section {
  FibreLayout lay;
  StrengthParameters s;
  double E;
  std::vector<double> sig, ep, wp;
  double kappa = 0.0;
  Section(int n, StrengthParameters st, double e) : lay(1.0, 1.0, n), s(st), E(e), sig(n), ep(n), wp(n) {}
  double go_to(double k) {  // returns M
    const double dk = k - kappa;
    kappa = k;
    double M = 0.0;
    for (int f = 0; f < lay.size(); ++f) {
      const FibreUpdate u = fibre_update(s, E, E / 2.6, sig[f], 0.0, -lay.z[f] * dk, 0.0, ep[f], wp[f], 1e-6);
      sig[f] = u.sigma; ep[f] += u.plastic_increment;
      M -= lay.z[f] * u.sigma * lay.area[f];
    }
    return M;
  }
};

double root(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm < 0) == (fa < 0)) { a = m; fa = fm; } else { b = m; }
  }
  return 0.5 * (a + b);
}

}  // namespace

TEST(FibreSection, FibreLawReturnsToTheYieldSurfaceInTensionAndShear) {
  const double E = 200e9, G = 77e9, Y = 250e6;
  // Uniaxial: the closed-form increment of perfect plasticity and of linear hardening.
  FibreUpdate u = fibre_update(j2(Y), E, G, 0.0, 0.0, 3e-3, 0.0, 0.0, 0.0, 1e-6);
  EXPECT_NEAR(u.sigma, Y, 1e-9 * Y);
  EXPECT_NEAR(u.plastic_increment, (E * 3e-3 - Y) / E, 1e-12);
  u = fibre_update(j2(Y, 2e9), E, G, 0.0, 0.0, 3e-3, 0.0, 0.0, 0.0, 1e-6);
  EXPECT_NEAR(u.plastic_increment, (E * 3e-3 - Y) / (E + 2e9), 1e-12);
  EXPECT_NEAR(u.sigma, Y + 2e9 * u.plastic_increment, 1e-9 * Y);
  // Combined: on the surface sqrt(sigma^2 + 3 tau^2) = Y, with the flow direction (sigma, 3 tau).
  u = fibre_update(j2(Y), E, G, 0.0, 0.0, 1.5e-3, 4e-3, 0.0, 0.0, 1e-6);
  EXPECT_NEAR(std::sqrt(u.sigma * u.sigma + 3 * u.tau * u.tau), Y, 1e-9 * Y);
  const double dep = 1.5e-3 - u.sigma / E, dgp = 4e-3 - u.tau / G;  // plastic strains
  EXPECT_NEAR(dep / dgp, u.sigma / (3 * u.tau), 1e-8);
  // Elastic below yield.
  u = fibre_update(j2(Y), E, G, 0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 1e-6);
  EXPECT_EQ(u.plastic_increment, 0.0);
  EXPECT_DOUBLE_EQ(u.sigma, E * 1e-3);
}

TEST(FibreSection, LayoutGivesTheExactPlasticMomentAndTheShearStiffness) {
  for (int n : {2, 8, 40}) {
    const FibreLayout lay(0.01, 0.02, n);
    double s = 0.0, k = 0.0;
    for (int f = 0; f < n; ++f) { s += std::abs(lay.z[f]) * lay.area[f]; k += lay.phi[f] * lay.phi[f] * lay.area[f]; }
    EXPECT_NEAR(s, 0.01 * 0.02 * 0.02 / 4, 1e-15);                 // M0 / sigma0 = b H^2 / 4
    EXPECT_NEAR(k, 5.0 / 6.0 * 0.01 * 0.02, 1e-15);               // k_s A
    EXPECT_NEAR(lay.second_moment(), 0.01 * std::pow(0.02, 3) / 12 * (1.0 - 1.0 / (n * n)), 1e-18);
  }
}

TEST(FibreSection, MomentCurvatureFollowsTheElasticPlasticRectangle) {
  // b = H = 1: M0 = sigma0 / 4, kappa_y = 2 sigma0 / (E H); M / M0 = 1 - (kappa_y / kappa)^2 / 3 beyond.
  const double E = 70e9, Y = 35e6, M0 = Y / 4, ky = 2 * Y / E;
  Section sec(400, j2(Y), E);
  double M = 0.0;
  for (int k = 1; k <= 2000; ++k) {
    const double kappa = 50.0 * ky * k / 2000.0;
    M = sec.go_to(kappa);
    const double r = kappa / ky;
    const double exact = r <= 1.0 ? 2.0 / 3.0 * r : 1.0 - 1.0 / (3.0 * r * r);
    EXPECT_NEAR(M / M0, exact, 2e-3) << "kappa / kappa_y = " << r;
    if (k == 40) {  // the elastic limit, kappa = kappa_y
      EXPECT_NEAR(M / M0, 2.0 / 3.0, 2e-3);
    }
  }
  EXPECT_NEAR(M / M0, 1.0 - 1.0 / 7500.0, 1e-4);          // asymptote M0 at 50 kappa_y
  // Elastic unloading (slope EI) over a moment change of up to 2 M_y = 4/3 M0, then reversed
  // yield towards -M0.
  const double EI = E * sec.lay.second_moment();
  const double Mu = sec.go_to(50.0 * ky - 1.3 * ky);
  EXPECT_NEAR((M - Mu) / (EI * 1.3 * ky), 1.0, 1e-9);
  EXPECT_NEAR(sec.go_to(50.0 * ky - 2.0 * ky) / M0, 1.0 - 4.0 / 3.0, 5e-3);  // just at reverse yield
  EXPECT_NEAR(sec.go_to(-50.0 * ky) / M0, -1.0, 1e-3);
}

TEST(FibreBeam, StaticTipLoadGivesTheTimoshenkoDeflection) {
  // Dynamic relaxation (mass damping near critical for the first mode) to the static tip load P:
  // w = P L^3 / (3 E I) + P L / (k G A), I = b H^3 / 12.
  for (Kinematics kin : {Kinematics::Corotational, Kinematics::Linear}) {
    BeamParameters p = aluminium(40, 40);
    p.kinematics = kin;
    p.damping = 1.0e4;
    FibreBeam beam(p);
    const double P = 1.0;
    beam.set_nodal_load(40, 0.0, -P, 0.0);
    beam.advance(8e-3);
    const double I = 0.01 * 1e-6 / 12, A = 1e-4;
    const double w = P * 1e-3 / (3 * 70e9 * I) + P * 0.1 / (5.0 / 6.0 * p.shear_modulus * A);
    EXPECT_NEAR(-beam.z()[40] / w, 1.0, 5e-3);
    EXPECT_NEAR(beam.bending_moment()[0], -P * (0.1 - 0.5 * 0.1 / 40), 1e-3 * P * 0.1);  // M(x) = -P (L - x)
  }
}

TEST(FibreBeam, TipMomentBendsEveryElementToTheElasticPlasticCurvature) {
  // Pure bending: a tip moment 0.95 M0 gives kappa = kappa_y / sqrt(3 (1 - M / M0)) along the beam.
  BeamParameters p = aluminium(10, 100);
  p.strength = j2(35e6);
  p.damping = 3.0e3;  // below critical for the elastic first mode: the yielded beam is much softer
  FibreBeam beam(p);
  const double M0 = 35e6 * 0.01 * 1e-4 / 4, ky = 2 * 35e6 / (70e9 * 0.01);
  // Quasi-static: a suddenly applied moment would overshoot (dynamic factor 2) and leave plastic
  // curvature beyond the static value, so the load is ramped over 33 elastic periods, then held.
  for (int k = 1; k <= 1000; ++k) {
    beam.set_nodal_load(10, 0.0, 0.0, 0.95 * M0 * k / 1000.0);
    beam.advance(k * 4e-5);
  }
  beam.advance(80e-3);
  for (int e = 0; e < 10; ++e) {
    EXPECT_NEAR(beam.bending_moment()[e] / M0, 0.95, 2e-3);
    EXPECT_NEAR(beam.curvature()[e] / (ky / std::sqrt(3 * 0.05)), 1.0, 1e-2);
  }
}

TEST(FibreBeam, FirstNaturalFrequencyWithAndWithoutTipMass) {
  // Slender (L / H = 50) steel cantilever, stiff shear (Euler-Bernoulli limit); the frequency
  // equation 1 + cos(bL) cosh(bL) + mu bL (cos bL sinh bL - sin bL cosh bL) = 0, mu = M / (rho A L),
  // omega = (bL)^2 sqrt(E I / (rho A L^4)) with the fibres' I.
  for (double mu : {0.0, 1.0}) {
    BeamParameters p;
    p.length = 0.5; p.width = 0.01; p.depth = 0.01;
    p.density = 7850.0; p.youngs_modulus = 210e9; p.shear_modulus = 80.8e9;
    p.elements = 50; p.fibres = 20; p.shear_factor = 10.0;
    const double mL = p.density * 1e-4 * p.length;
    p.tip_mass = mu * mL;
    FibreBeam beam(p);
    const double bL = root([mu](double x) {
      return 1 + std::cos(x) * std::cosh(x) + mu * x * (std::cos(x) * std::sinh(x) - std::sin(x) * std::cosh(x));
    }, 0.5, 3.0);
    const double EI = p.youngs_modulus * beam.layout().second_moment();
    const double omega = bL * bL * std::sqrt(EI / (mL * std::pow(p.length, 3)));
    // Start in the static deflection shape (velocity), count upward zero crossings of the tip.
    std::vector<double> vx(51, 0.0), vz(51), om(51);
    for (int i = 0; i <= 50; ++i) {
      const double s = i / 50.0;
      vz[i] = 0.5 * s * s * (3 - s);
      om[i] = 1.5 * s * (2 - s) / p.length;
    }
    beam.set_velocities(vx, vz, om);
    const double T = 2 * M_PI / omega, step = T / 400;
    std::vector<double> crossings;
    double prev = 0.0, t_prev = 0.0;
    for (int k = 1; k <= 400 * 4 + 100; ++k) {
      beam.advance(k * step);
      const double w = beam.z()[50];
      if (prev > 0.0 && w <= 0.0) crossings.push_back(beam.time() - (beam.time() - t_prev) * w / (w - prev));
      prev = w;
      t_prev = beam.time();
    }
    ASSERT_GE(crossings.size(), 4u);
    const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
    EXPECT_NEAR(period / T, 1.0, 5e-3) << "mu = " << mu << ", bL = " << bL;
  }
}

TEST(FibreBeam, StruckCantileverBalancesEnergy) {
  // The parkes case: tip mass 0.05 kg at 6 m/s (the impact already shared with the tip node).
  BeamParameters p = aluminium(50, 20);
  p.strength = j2(35e6);
  p.tip_mass = 0.05;
  FibreBeam beam(p);
  std::vector<double> vx(51, 0.0), vz(51, 0.0), om(51, 0.0);
  vz[50] = -6.0;
  beam.set_velocities(vx, vz, om);
  const double E0 = beam.energies().total();
  double worst = 0.0;
  for (int k = 1; k <= 100; ++k) {
    beam.advance(k * 5e-5);
    worst = std::max(worst, std::abs(beam.energies().total() - E0));
  }
  const BeamEnergies en = beam.energies();
  EXPECT_LT(worst / E0, 5e-3);
  EXPECT_GT(en.plastic_work, 0.5 * E0);  // most of the impact energy is dissipated plastically
}

TEST(FibreBeam, TipRotaryInertiaCarriesItsKineticEnergyAndConservesIt) {
  // A striker with rotary inertia J on the tip node: 1/2 J omega^2 more kinetic energy at the
  // start, the balance kept while the beam vibrates, and a negative J refused by name.
  BeamParameters p = aluminium(20, 10);
  p.tip_mass = 0.05;
  FibreBeam point(p);
  p.tip_rotary_inertia = 4e-7;
  FibreBeam spun(p);
  std::vector<double> vx(21, 0.0), vz(21, 0.0), om(21, 0.0);
  om[20] = 50.0;
  point.set_velocities(vx, vz, om);
  spun.set_velocities(vx, vz, om);
  EXPECT_NEAR(spun.energies().kinetic - point.energies().kinetic, 0.5 * 4e-7 * 2500.0, 1e-15);
  const double E0 = spun.energies().total();
  spun.advance(2e-3);
  // A spun tip node excites the stiffest modes, whose central-difference energy (kinetic at the
  // half step) oscillates by O((omega dt)^2): the struck cantilever's 5e-3 bound.
  EXPECT_LT(std::abs(spun.energies().total() - E0), 5e-3 * E0);
  EXPECT_GT(spun.energies().elastic, 0.0);
  p.tip_rotary_inertia = -1.0;
  try { FibreBeam bad(p); FAIL(); } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tip_rotary_inertia"), std::string::npos);
  }
}

TEST(FibreBeam, BadParametersNameThemselves) {
  auto msg = [](BeamParameters p) {
    try { FibreBeam b(p); } catch (const std::invalid_argument& e) { return std::string(e.what()); }
    return std::string();
  };
  BeamParameters p = aluminium(0, 20);
  EXPECT_NE(msg(p).find("elements"), std::string::npos);
  p = aluminium(10, 1);
  EXPECT_NE(msg(p).find("fibres"), std::string::npos);
  p = aluminium(10, 10); p.depth = -1;
  EXPECT_NE(msg(p).find("depth"), std::string::npos);
}
