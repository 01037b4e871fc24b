#pragma once
// Load and store one particle's vectors and tensors from the component-major field arrays
// (field[c * n + i]); shared by the solver's passes. Internal to the solver.
#include <Eigen/Dense>
#include <cstddef>
#include <vector>

namespace sphimpact::detail {

template <int Dim>
using Vec = Eigen::Matrix<double, Dim, 1>;
template <int Dim>
using Mat = Eigen::Matrix<double, Dim, Dim>;

// Symmetric 3x3 <-> stored components (xx, yy, zz, xy[, yz, zx]).
template <int Dim>
Eigen::Matrix3d load_sym(const std::vector<double>& f, std::size_t n, std::size_t i) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  S(0, 0) = f[0 * n + i]; S(1, 1) = f[1 * n + i]; S(2, 2) = f[2 * n + i];
  S(0, 1) = S(1, 0) = f[3 * n + i];
  if constexpr (Dim == 3) {
    S(1, 2) = S(2, 1) = f[4 * n + i];
    S(2, 0) = S(0, 2) = f[5 * n + i];
  }
  return S;
}
template <int Dim>
void store_sym(std::vector<double>& f, std::size_t n, std::size_t i, const Eigen::Matrix3d& S) {
  f[0 * n + i] = S(0, 0); f[1 * n + i] = S(1, 1); f[2 * n + i] = S(2, 2); f[3 * n + i] = S(0, 1);
  if constexpr (Dim == 3) { f[4 * n + i] = S(1, 2); f[5 * n + i] = S(2, 0); }
}
template <int Dim>
Mat<Dim> load_mat(const std::vector<double>& f, std::size_t n, std::size_t i) {
  Mat<Dim> M;
  for (int a = 0; a < Dim; ++a)
    for (int b = 0; b < Dim; ++b) M(a, b) = f[(a * Dim + b) * n + i];
  return M;
}
template <int Dim>
void store_mat(std::vector<double>& f, std::size_t n, std::size_t i, const Mat<Dim>& M) {
  for (int a = 0; a < Dim; ++a)
    for (int b = 0; b < Dim; ++b) f[(a * Dim + b) * n + i] = M(a, b);
}
template <int Dim>
Vec<Dim> load_vec(const std::vector<double>& f, std::size_t n, std::size_t i) {
  Vec<Dim> v;
  for (int a = 0; a < Dim; ++a) v(a) = f[a * n + i];
  return v;
}

}  // namespace sphimpact::detail
