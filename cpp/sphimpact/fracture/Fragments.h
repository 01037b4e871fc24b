#pragma once
// Fragments of a fracturing body: the connected components of its particles over the bonds that
// still hold (damage below 1), and each component's mass, momentum, centre of mass and kinetic
// energy. Serial union-find: its labels depend on the bonds only, never on threads or visit order.
#include <Eigen/Dense>
#include <cstddef>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace sphimpact {

/// Component label (0, 1, ...) of every particle over the bonds (pair_i[b], pair_j[b]) whose damage
/// is below 1. Components are numbered in the order of their lowest particle index.
inline std::vector<int> fragment_labels(int n, const std::vector<int>& pair_i, const std::vector<int>& pair_j,
                                        const std::vector<double>& damage) {
  if (pair_i.size() != pair_j.size() || pair_i.size() != damage.size())
    throw std::invalid_argument("fragment_labels: pair_i, pair_j and damage must have the same length");
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int a) {
    while (parent[a] != a) {
      parent[a] = parent[parent[a]];  // path halving
      a = parent[a];
    }
    return a;
  };
  for (std::size_t b = 0; b < pair_i.size(); ++b) {
    const int i = pair_i[b], j = pair_j[b];
    if (i < 0 || j < 0 || i >= n || j >= n)
      throw std::invalid_argument("fragment_labels: a bond names a particle outside [0, n)");
    if (!(damage[b] < 1.0)) continue;
    const int ri = root(i), rj = root(j);
    if (ri != rj) {  // the lower root wins, so a component's root is its lowest index
      if (ri < rj) parent[rj] = ri; else parent[ri] = rj;
    }
  }
  std::vector<int> label(static_cast<std::size_t>(n), -1);
  int next = 0;
  for (int a = 0; a < n; ++a) {
    const int r = root(a);
    if (label[r] < 0) label[r] = next++;
    label[a] = label[r];
  }
  return label;
}

/// One fragment's totals (SI; in 2D per metre of depth).
template <int Dim>
struct Fragment {
  int particles = 0;
  double mass = 0.0;                                     // kg
  Eigen::Matrix<double, Dim, 1> momentum = Eigen::Matrix<double, Dim, 1>::Zero();        // kg m/s
  Eigen::Matrix<double, Dim, 1> centre_of_mass = Eigen::Matrix<double, Dim, 1>::Zero();  // m
  double kinetic_energy = 0.0;                           // J
};

/// Totals of each labelled fragment from component-major positions and velocities (x[c * n + a]).
template <int Dim>
std::vector<Fragment<Dim>> fragment_totals(const std::vector<int>& label, const std::vector<double>& mass,
                                           const std::vector<double>& x, const std::vector<double>& v) {
  const std::size_t n = label.size();
  if (mass.size() != n || x.size() != Dim * n || v.size() != Dim * n)
    throw std::invalid_argument("fragment_totals: mass, position and velocity must match the labels");
  int count = 0;
  for (int l : label) count = std::max(count, l + 1);
  std::vector<Fragment<Dim>> out(static_cast<std::size_t>(count));
  for (std::size_t a = 0; a < n; ++a) {
    Fragment<Dim>& f = out[label[a]];
    const double m = mass[a];
    f.particles += 1;
    f.mass += m;
    double v2 = 0.0;
    for (int c = 0; c < Dim; ++c) {
      f.momentum(c) += m * v[c * n + a];
      f.centre_of_mass(c) += m * x[c * n + a];
      v2 += v[c * n + a] * v[c * n + a];
    }
    f.kinetic_energy += 0.5 * m * v2;
  }
  for (Fragment<Dim>& f : out)
    if (f.mass > 0.0) f.centre_of_mass /= f.mass;
  return out;
}

}  // namespace sphimpact
