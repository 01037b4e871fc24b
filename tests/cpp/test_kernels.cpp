// Kernel moments on a fine lattice: sum V W = 1, sum V grad W = 0, sum V x (x) grad W = -I
// (x relative to the kernel centre), zero at and beyond the support; for every kernel and dimension.
#include <gtest/gtest.h>

#include <cmath>

#include "sphimpact/kernels/Kernels.h"

using namespace sphimpact;

namespace {

template <int Dim, class K>
void check_moments() {
  const double h = 1.0, dq = 0.02;
  const double R = K::support() * h;
  const int n = static_cast<int>(std::ceil(R / dq)) + 1;
  double m0 = 0.0, m1[3] = {0, 0, 0}, m2[3][3] = {{0}};
  // Offset lattice (centre not on a node) so symmetry does not hide errors.
  const double off = 0.37 * dq;
  int idx[3] = {0, 0, 0};
  const double vol = std::pow(dq, Dim);
  for (idx[0] = -n; idx[0] <= n; ++idx[0])
    for (idx[1] = (Dim > 1 ? -n : 0); idx[1] <= (Dim > 1 ? n : 0); ++idx[1])
      for (idx[2] = (Dim > 2 ? -n : 0); idx[2] <= (Dim > 2 ? n : 0); ++idx[2]) {
        double x[3] = {0, 0, 0}, r2 = 0;
        for (int a = 0; a < Dim; ++a) { x[a] = idx[a] * dq + off; r2 += x[a] * x[a]; }
        const double r = std::sqrt(r2);
        m0 += vol * K::W(r, h);
        if (r == 0.0) continue;
        const double g = K::dW(r, h) / r;  // grad W = g x (gradient w.r.t. x)
        for (int a = 0; a < Dim; ++a) {
          m1[a] += vol * g * x[a];
          for (int b = 0; b < Dim; ++b) m2[a][b] += vol * x[a] * g * x[b];
        }
      }
  EXPECT_NEAR(m0, 1.0, 2e-4);
  for (int a = 0; a < Dim; ++a) {
    EXPECT_NEAR(m1[a], 0.0, 1e-3);
    for (int b = 0; b < Dim; ++b) EXPECT_NEAR(m2[a][b], a == b ? -1.0 : 0.0, 2e-4);
  }
  EXPECT_EQ(K::W(R, h), 0.0);
  EXPECT_EQ(K::dW(R, h), 0.0);
  EXPECT_EQ(K::W(1.5 * R, h), 0.0);
  EXPECT_GT(K::W(0.0, h), 0.0);
  // dW is the derivative of W (central difference).
  for (double q : {0.3, 0.9, 1.2, 1.7, 2.4}) {
    if (q >= K::support()) continue;
    const double e = 1e-6;
    EXPECT_NEAR(K::dW(q, h), (K::W(q + e, h) - K::W(q - e, h)) / (2 * e), 1e-6);
  }
}

}  // namespace

TEST(Kernels, CubicSplineMoments) {
  check_moments<1, CubicSpline<1>>();
  check_moments<2, CubicSpline<2>>();
  check_moments<3, CubicSpline<3>>();
}
TEST(Kernels, WendlandC2Moments) {
  check_moments<1, WendlandC2<1>>();
  check_moments<2, WendlandC2<2>>();
  check_moments<3, WendlandC2<3>>();
}
TEST(Kernels, QuinticMoments) {
  check_moments<1, QuinticSpline<1>>();
  check_moments<2, QuinticSpline<2>>();
  check_moments<3, QuinticSpline<3>>();
}
TEST(Kernels, NamesRoundTrip) {
  for (const char* n : {"cubic_spline", "wendland_c2", "quintic"})
    EXPECT_STREQ(kernel_name(kernel_kind_from_name(n)), n);
  EXPECT_THROW(kernel_kind_from_name("gaussian"), std::invalid_argument);
}
