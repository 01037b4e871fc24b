// The nonlocal average's rows and weights (fracture/NonlocalAverage.h): normalised, symmetric in
// their unnormalised part, within one body and one radius, and empty where a body has none.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sphimpact/fracture/NonlocalAverage.h"

using namespace sphimpact;

namespace {
// A dx lattice of nx x ny points, component-major.
std::vector<double> lattice(int nx, int ny, double dx) {
  const std::size_t n = static_cast<std::size_t>(nx * ny);
  std::vector<double> X(2 * n);
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < ny; ++b) {
      const std::size_t i = static_cast<std::size_t>(a * ny + b);
      X[i] = (a + 0.5) * dx;
      X[n + i] = (b + 0.5) * dx;
    }
  return X;
}
}  // namespace

TEST(NonlocalAverage, WeightFallsSmoothlyToZeroAtTheRadius) {
  EXPECT_DOUBLE_EQ(nonlocal_weight(0.0, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(nonlocal_weight(1.0, 2.0), 0.5625);  // (1 - 1/4)^2
  EXPECT_DOUBLE_EQ(nonlocal_weight(2.0, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(nonlocal_weight(3.0, 2.0), 0.0);
}

TEST(NonlocalAverage, RowsAreNormalisedWithinTheirBodyAndRadius) {
  const double dx = 1e-3, R = 3.2e-3;
  const int nx = 16, ny = 10;
  const std::vector<double> X = lattice(nx, ny, dx);
  const std::size_t n = static_cast<std::size_t>(nx * ny);
  std::vector<double> V(n, dx * dx);
  std::vector<std::int32_t> body(n, 0);
  for (std::size_t i = 0; i < n; ++i) body[i] = X[i] > 8e-3 ? 1 : 0;
  NonlocalAverage<2> avg;
  avg.setup(X, n, V.data(), body.data(), {R, 0.0});
  ASSERT_TRUE(avg.active());
  for (std::size_t i = 0; i < n; ++i) {
    if (body[i] == 1) {
      EXPECT_FALSE(avg.averages(i));
      continue;
    }
    double total = 0.0;
    bool self = false;
    for (std::size_t e = 0; e < avg.row_size(i); ++e) {
      const std::size_t j = avg.row_index(i)[e];
      EXPECT_EQ(body[j], 0);
      EXPECT_LT(std::hypot(X[i] - X[j], X[n + i] - X[n + j]), R);
      if (e > 0) {
        EXPECT_LT(avg.row_index(i)[e - 1], j);  // ascending: one fixed order
      }
      self = self || j == i;
      total += avg.row_weight(i)[e];
    }
    EXPECT_TRUE(self);
    EXPECT_NEAR(total, 1.0, 1e-14);
  }
  // An interior point's row holds the lattice points of the disc r < R: 37 for R = 3.2 dx.
  EXPECT_EQ(avg.row_size(static_cast<std::size_t>(4 * ny + 5)), 37u);
}

TEST(NonlocalAverage, NoRadiusNoRows) {
  const std::vector<double> X = lattice(4, 4, 1e-3);
  std::vector<double> V(16, 1e-6);
  std::vector<std::int32_t> body(16, 0);
  NonlocalAverage<2> avg;
  avg.setup(X, 16, V.data(), body.data(), {0.0});
  EXPECT_FALSE(avg.active());
  EXPECT_EQ(avg.entries(), 0u);
}
