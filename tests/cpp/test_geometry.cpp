// The geometry policies (Geometry.h): with_geometry's choice, Planar's constants and no-ops (which
// keep the planar arithmetic as it was without the policy) and Axisymmetric's ring quantities.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "sphimpact/geometry/Geometry.h"

using namespace sphimpact;

namespace {
template <int Dim>
Geometry chosen(Geometry kind) {
  return with_geometry<Dim>(kind, [](auto g) { return decltype(g)::kind; });
}

// One particle at r = 0.2 m moving outwards at 3 m/s, F = diag(1.1, 0.9), S_hoop = 5 Pa, p = 2 Pa.
ParticleStore<2> ring_particle(double det_scale = 1.0) {
  ParticleStore<2> p;
  p.append(1);
  p.position = {0.2, 0.5};
  p.velocity = {3.0, -1.0};
  p.deformation_gradient = {1.1 * det_scale, 0.0, 0.0, 0.9};
  p.deviatoric_stress = {1.0, -6.0, 5.0, 0.5};
  p.pressure = {2.0};
  return p;
}
}  // namespace

TEST(GeometryPolicy, ChosenOncePerRunAndThreeDimensionsArePlanar) {
  EXPECT_EQ(chosen<2>(Geometry::Planar), Geometry::Planar);
  EXPECT_EQ(chosen<2>(Geometry::Axisymmetric), Geometry::Axisymmetric);
  EXPECT_EQ(chosen<3>(Geometry::Planar), Geometry::Planar);
  EXPECT_EQ(chosen<3>(Geometry::Axisymmetric), Geometry::Planar);  // no 3D body of revolution is compiled
}

TEST(GeometryPolicy, PlanarIsUnitRadiiAndNoHoopTerms) {
  const ParticleStore<2> p = ring_particle();
  EXPECT_EQ(Planar::volume(4e-6, 0.2), 4e-6);
  EXPECT_EQ(Planar::reference_volume(4e-6, 0.2), 4e-6);
  EXPECT_EQ(Planar::piola_radius(p, 0), 1.0);
  EXPECT_EQ(Planar::pair_radius(0.2, 0.3), 1.0);
  EXPECT_EQ(Planar::contact_arc(0.2, 0.3), 1.0);
  EXPECT_EQ(Planar::material_plane(PlaneKind::Stress), PlaneKind::Stress);
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  Planar::hoop_rate(L, p, 0);
  EXPECT_EQ(L(2, 2), 0.0);
  double power = -0.0;  // untouched: not even + 0.0, which would turn -0 into +0
  Planar::hoop_power(power, 1.0, 2.0, 3.0, 4.0);
  EXPECT_TRUE(std::signbit(power));
  detail::Vec<2> F(1.0, 2.0);
  Planar::hoop_force(F, p, 0, 7.0);
  EXPECT_EQ(F, detail::Vec<2>(1.0, 2.0));
}

TEST(GeometryPolicy, AxisymmetricRingQuantities) {
  const ParticleStore<2> p = ring_particle();
  EXPECT_DOUBLE_EQ(Axisymmetric::volume(4e-6, 0.2), 0.8e-6);  // per radian: r dx^2
  EXPECT_DOUBLE_EQ(Axisymmetric::reference_volume(0.8e-6, 0.2), 4e-6);  // back to the meridian area
  EXPECT_EQ(Axisymmetric::piola_radius(p, 0), 0.2);                     // the current radius
  EXPECT_EQ(Axisymmetric::pair_radius(0.2, 0.3), 0.25);
  EXPECT_EQ(Axisymmetric::contact_arc(0.2, 0.3), 0.25);
  EXPECT_EQ(Axisymmetric::material_plane(PlaneKind::Strain), PlaneKind::Axisymmetric);
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  Axisymmetric::hoop_rate(L, p, 0);
  EXPECT_DOUBLE_EQ(L(2, 2), 3.0 / 0.2);  // v_r / r
  double power = 1.0;
  Axisymmetric::hoop_power(power, 1.0, 5.0, 2.0, 15.0);  // trapezoid of 1 and 5 - 2 times the rate
  EXPECT_DOUBLE_EQ(power, 1.0 + 0.5 * (1.0 + 3.0) * 15.0);
  detail::Vec<2> F(1.0, 2.0);
  Axisymmetric::hoop_force(F, p, 0, 7.0);  // -A det(F) (S_hoop - p) along r
  EXPECT_DOUBLE_EQ(F(0), 1.0 - 7.0 * (1.1 * 0.9) * (5.0 - 2.0));
  EXPECT_EQ(F(1), 2.0);
}

TEST(GeometryPolicy, DebrisHasNeitherHoopRateNorHoopForce) {
  const ParticleStore<2> p = ring_particle(-1.0);  // an inverted family: no usable F
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  Axisymmetric::hoop_rate(L, p, 0);
  EXPECT_EQ(L(2, 2), 0.0);
  detail::Vec<2> F(1.0, 2.0);
  Axisymmetric::hoop_force(F, p, 0, 7.0);
  EXPECT_EQ(F, detail::Vec<2>(1.0, 2.0));
}
