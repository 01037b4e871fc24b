// The J2 return mapping and the flow-stress laws at a single material point.
#include <gtest/gtest.h>

#include <random>

#include "sphimpact/materials/MaterialUpdate.h"

#include "StrengthFixtures.h"

using namespace sphimpact;
using sphimpact::test::j2;

namespace {
Eigen::Matrix3d random_deviator(std::mt19937& rng, double scale) {
  std::normal_distribution<double> nd(0.0, scale);
  Eigen::Matrix3d S;
  for (int a = 0; a < 3; ++a)
    for (int b = a; b < 3; ++b) S(a, b) = S(b, a) = nd(rng);
  return S - S.trace() / 3.0 * Eigen::Matrix3d::Identity();
}
}  // namespace

TEST(Strength, PerfectPlasticityReturnsToTheSurfaceWithTheClosedFormIncrement) {
  const double G = 80e9, Y = 250e6;
  std::mt19937 rng(7);
  for (int k = 0; k < 200; ++k) {
    Eigen::Matrix3d S = random_deviator(rng, 300e6);
    const Eigen::Matrix3d trial = S;
    const double q = von_mises(S);
    const ReturnResult r = radial_return(j2(Y), G, 1e-7, 0.0, 0.0, S);
    if (q <= Y) {
      EXPECT_EQ(r.plastic_increment, 0.0);
      EXPECT_EQ((S - trial).norm(), 0.0);
      continue;
    }
    EXPECT_NEAR(von_mises(S), Y, 1e-10 * Y);
    EXPECT_NEAR(r.plastic_increment, (q - Y) / (3 * G), 1e-12 * (q - Y) / G);
    // Radial: the returned deviator is parallel to the trial one.
    EXPECT_LT((S / S.norm() - trial / trial.norm()).norm(), 1e-12);
  }
}

TEST(Strength, LinearHardeningIncrementAndFlowStress) {
  const double G = 80e9, Y = 250e6, H = 2e9, ep = 0.01;
  std::mt19937 rng(11);
  for (int k = 0; k < 100; ++k) {
    Eigen::Matrix3d S = random_deviator(rng, 500e6);
    const double q = von_mises(S), y0 = Y + H * ep;
    const ReturnResult r = radial_return(j2(Y, H), G, 1e-7, ep, 0.0, S);
    if (q <= y0) continue;
    EXPECT_NEAR(r.plastic_increment, (q - y0) / (3 * G + H), 1e-10 * (q - y0) / G);
    EXPECT_NEAR(von_mises(S), y0 + H * r.plastic_increment, 1e-10 * Y);
  }
}

TEST(Strength, CowperSymondsConsistencyAtTheImpliedRate) {
  StrengthParameters s = j2(250e6);
  s.cs_d = 40.4; s.cs_q = 5.0;
  const double G = 80e9, dt = 1e-6;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  S(0, 0) = 2.0 / 3.0 * 600e6; S(1, 1) = S(2, 2) = -1.0 / 3.0 * 600e6;  // sigma_eq = 600 MPa
  const double q = von_mises(S);
  const ReturnResult r = radial_return(s, G, dt, 0.0, 0.0, S);
  const double rate = r.plastic_increment / dt;
  EXPECT_GT(rate, 0.0);
  // The returned stress is the dynamic flow stress at the rate the step itself implies...
  EXPECT_NEAR(von_mises(S), 250e6 * (1.0 + std::pow(rate / 40.4, 0.2)), 1e-9 * 250e6);
  // ... and the increment closes the consistency condition.
  EXPECT_NEAR(q - 3 * G * r.plastic_increment, von_mises(S), 1e-9 * 250e6);
}

TEST(Strength, JohnsonCookFlowStressFormula) {
  StrengthParameters s;
  s.kind = StrengthKind::JohnsonCook;
  s.yield_stress = 90e6; s.jc_b = 292e6; s.jc_n = 0.31; s.jc_c = 0.025; s.jc_reference_rate = 1.0;
  s.jc_m = 1.09; s.room_temperature = 293.0; s.melt_temperature = 1356.0; s.specific_heat = 383.0;
  s.taylor_quinney = 0.9;
  const double ep = 0.2, rate = 1000.0, wp = 5e4;
  const double T = 293.0 + 0.9 * wp / 383.0, Ts = (T - 293.0) / (1356.0 - 293.0);
  const double expected = (90e6 + 292e6 * std::pow(ep, 0.31)) * (1 + 0.025 * std::log(rate)) * (1 - std::pow(Ts, 1.09));
  EXPECT_NEAR(flow_stress(s, ep, rate, wp), expected, 1e-9 * expected);
  // Below the reference rate the rate factor is 1 (no strength loss from slow loading).
  EXPECT_NEAR(flow_stress(s, ep, 0.01, 0.0), 90e6 + 292e6 * std::pow(ep, 0.31), 1.0);
}

TEST(Strength, PlaneStressReturnKeepsSigmaZzZero) {
  MaterialParameters m;
  m.density = 2700; m.youngs_modulus = 70e9; m.poisson_ratio = 0.33; m.strength = j2(35e6);
  const LinearEos eos{m.density, m.bulk_modulus()};
  MaterialPoint mp; mp.density = m.density;
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  L(0, 0) = 300.0; L(1, 1) = -100.0; L(0, 1) = 250.0;
  for (int k = 0; k < 400; ++k) {
    const MaterialResponse r = material_update(m, eos, 2, PlaneKind::Stress, L, 1e-7, mp);
    EXPECT_NEAR(mp.S(2, 2) - r.pressure, 0.0, 1e-9 * 35e6) << "step " << k;
    EXPECT_LE(von_mises(mp.S), 35e6 * (1 + 1e-10));  // S is the deviator of sigma: never outside
  }
  EXPECT_GT(mp.plastic_strain, 0.0);
  EXPECT_GT(mp.plastic_work, 0.0);
}

TEST(Strength, ValidationNamesTheParameter) {
  StrengthParameters s = j2(-1.0);
  try { s.validate(); FAIL(); } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("yield_stress"), std::string::npos);
  }
  s = j2(1e6); s.cs_d = 10.0; s.cs_q = 0.0;
  try { s.validate(); FAIL(); } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cowper_symonds_q"), std::string::npos);
  }
}
