// The hypoelastic law at a single material point.
#include <gtest/gtest.h>

#include "sphimpact/materials/MaterialUpdate.h"

using namespace sphimpact;

namespace {
MaterialParameters steel() {
  MaterialParameters m;
  m.density = 7850; m.youngs_modulus = 210e9; m.poisson_ratio = 0.3;
  return m;
}
}  // namespace

TEST(Elastic, SimpleShearRateGivesTwoGGamma) {
  const auto m = steel();
  MaterialPoint mp; mp.density = m.density;
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  L(0, 1) = 1.0;  // v_x = y: D_xy = 1/2, Omega_xy = 1/2
  const double dt = 1e-6;
  material_update(m, LinearEos{m.density, m.bulk_modulus()}, 3, PlaneKind::Strain, L, dt, mp);
  EXPECT_NEAR(mp.S(0, 1), 2 * m.shear_modulus() * 0.5 * dt, 1e-9 * m.shear_modulus() * dt);
  EXPECT_NEAR(mp.S(0, 0), 0.0, 1e-6);  // rotation of a zero stress adds nothing
}

TEST(Elastic, JaumannRotationOfAStressState) {
  // A rigid spin rotates the stress: dS/dt = Omega S - S Omega, checked against its closed form.
  const auto m = steel();
  MaterialPoint mp; mp.density = m.density;
  mp.S << 2e6, 0, 0, 0, -1e6, 0, 0, 0, -1e6;
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  L(0, 1) = -1.0; L(1, 0) = 1.0;  // rigid rotation about z at 1 rad/s
  const double dt = 1e-6;
  const Eigen::Matrix3d W = 0.5 * (L - L.transpose());
  const Eigen::Matrix3d expected = mp.S + dt * (W * mp.S - mp.S * W);
  material_update(m, LinearEos{m.density, m.bulk_modulus()}, 3, PlaneKind::Strain, L, dt, mp);
  EXPECT_LT((mp.S - expected).norm(), 1e-9 * 2e6);
  EXPECT_NEAR(mp.density, m.density, 1e-12 * m.density);  // no volume change
}

TEST(Elastic, UniaxialStrainPressureAndDeviator) {
  // Compression rate D_xx = -1 for dt: p = K (rho/rho0 - 1), S_xx = -4/3 G eps.
  const auto m = steel();
  MaterialPoint mp; mp.density = m.density;
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  L(0, 0) = -1.0;
  const double dt = 1e-7;
  auto r = material_update(m, LinearEos{m.density, m.bulk_modulus()}, 3, PlaneKind::Strain, L, dt, mp);
  const double eps = -dt;
  EXPECT_NEAR(r.pressure, m.bulk_modulus() * (std::exp(dt) - 1.0), 1e-6 * m.bulk_modulus() * dt);
  EXPECT_NEAR(mp.S(0, 0), 4.0 / 3.0 * m.shear_modulus() * eps, 1e-9 * m.shear_modulus() * dt);
  EXPECT_NEAR(r.sound_speed, m.longitudinal_speed(), 1e-3 * m.longitudinal_speed());
}

TEST(Elastic, PlaneStressKeepsSigmaZzZero) {
  const auto m = steel();
  MaterialPoint mp; mp.density = m.density;
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  L(0, 0) = 1.0; L(1, 1) = -0.2; L(0, 1) = 0.4;
  double p = 0;
  for (int k = 0; k < 100; ++k) {
    auto r = material_update(m, LinearEos{m.density, m.bulk_modulus()}, 2, PlaneKind::Stress, L, 1e-6, mp);
    p = r.pressure;
  }
  EXPECT_NEAR(-p + mp.S(2, 2), 0.0, 1e-6 * std::abs(p) + 1e-3);
  // Uniaxial-stress check: with sigma_yy also ~0 we would get E; here test the z contraction sign.
  EXPECT_LT(mp.thickness_ratio, 1.0);
}

TEST(Elastic, PlaneStressUniaxialGivesYoungsModulus) {
  // Uniaxial stress in the plane: D_xx = 1, D_yy chosen so sigma_yy = 0 -> sigma_xx = E eps.
  const auto m = steel();
  const double nu = m.poisson_ratio, dt = 1e-7;
  MaterialPoint mp; mp.density = m.density;
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  L(0, 0) = 1.0; L(1, 1) = -nu;
  auto r = material_update(m, LinearEos{m.density, m.bulk_modulus()}, 2, PlaneKind::Stress, L, dt, mp);
  const double sxx = -r.pressure + mp.S(0, 0), syy = -r.pressure + mp.S(1, 1);
  EXPECT_NEAR(sxx, m.youngs_modulus * dt, 1e-5 * m.youngs_modulus * dt);
  EXPECT_NEAR(syy, 0.0, 1e-5 * m.youngs_modulus * dt);
  EXPECT_NEAR(r.d_zz, -nu, 1e-5);
}

// The elastic predictor alone solves an elastic plane-stress step: the full update accepts its
// d_zz without iterating, under a fast, finite-strain rate where the thickness's exp(dt d_zz) is
// far from linear, for a pre-stressed point and both equations of state.
template <class Eos>
void expect_predictor_solves_elastic_step(const MaterialParameters& m, const Eos& eos) {
  MaterialPoint mp;
  mp.density = m.density * 1.002;
  mp.thickness_ratio = 0.999;
  mp.S << 3e7, 1e7, 0, 1e7, -1e7, 0, 0, 0, -2e7;
  mp.internal_energy = 50.0;
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  L(0, 0) = 300.0; L(1, 1) = -80.0; L(0, 1) = 150.0; L(1, 0) = -40.0;
  const double dt = 2e-6, G = m.shear_modulus();
  const double rho = mp.density * std::exp(-dt * (L(0, 0) + L(1, 1)));
  const double noise = plane_stress_rounding_floor(eos, rho, mp.internal_energy, G);
  const double x = elastic_plane_stress_rate(eos, G, m.poisson_ratio, dt, rho, mp.thickness_ratio, mp.internal_energy,
                                             mp.S(2, 2) - mp.S.trace() / 3.0, L(0, 0) + L(1, 1), noise);
  const auto r = material_update(m, eos, 2, PlaneKind::Stress, L, dt, mp);
  EXPECT_EQ(r.d_zz, x);
  EXPECT_LE(std::abs(-r.pressure + mp.S(2, 2)), noise);
  EXPECT_EQ(mp.plastic_strain, 0.0);
}

TEST(Elastic, PlaneStressElasticPredictorSolvesTheStepAlone) {
  const auto m = steel();
  expect_predictor_solves_elastic_step(m, LinearEos{m.density, m.bulk_modulus()});
  expect_predictor_solves_elastic_step(m, MieGruneisenEos{m.density, 4570.0, 1.49, 2.17});
}

TEST(Elastic, ValidationNamesTheParameter) {
  auto m = steel();
  m.poisson_ratio = 0.5;
  try { m.validate(); FAIL(); } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("poisson_ratio"), std::string::npos);
  }
}

TEST(Eos, MieGruneisenReducesToLinearForSmallCompression) {
  MieGruneisenEos mg{8930.0, 3940.0, 1.49, 2.0};
  const double rho = 8930.0 * (1 + 1e-6);
  EXPECT_NEAR(mg.pressure(rho, 0.0), 8930.0 * 3940.0 * 3940.0 * 1e-6, 1e-3 * 8930.0 * 3940.0 * 3940.0 * 1e-6);
  EXPECT_GT(mg.pressure(8930.0 * 1.1, 0.0), 8930.0 * 3940.0 * 3940.0 * 0.1);  // stiffens in compression
}
