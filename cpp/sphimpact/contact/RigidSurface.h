#pragma once
// A fixed rigid triangulated surface (3D) for the penalty contact of BodyContact: the signed
// distance of a point to its nearest point on the surface, within a reach. The sign is that of the
// nearest triangle's normal (its vertices counter-clockwise seen from outside, as a closed mesh's
// are), so a particle pushed through the surface is still pushed back out. The triangles are
// binned once on a grid of cells of the reach (each triangle in every cell its box, grown by the
// reach, overlaps), so that a query reads the triangles of one cell: no allocation, no search.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace sphimpact {

class RigidSurface {
 public:
  using V3 = Eigen::Vector3d;

  /// vertices: 3 per vertex (m); faces: 3 vertex indices per triangle; reach: the largest distance
  /// a query asks about (m), the bins' cell.
  RigidSurface(std::vector<double> vertices, std::vector<std::int64_t> faces, double reach)
      : vertices_(std::move(vertices)), faces_(std::move(faces)), reach_(reach) {
    const std::size_t nv = vertices_.size() / 3, nf = faces_.size() / 3;
    if (nf == 0 || vertices_.size() % 3 || faces_.size() % 3)
      throw std::invalid_argument("rigid surface: needs 3 coordinates per vertex and at least one triangle of 3 vertices");
    for (double v : vertices_)
      if (!std::isfinite(v)) throw std::invalid_argument("rigid surface: vertices must be finite");
    for (std::int64_t f : faces_)
      if (f < 0 || static_cast<std::size_t>(f) >= nv)
        throw std::invalid_argument("rigid surface: a triangle names vertex " + std::to_string(f) + " of " +
                                    std::to_string(nv));
    if (!(reach_ > 0.0)) throw std::invalid_argument("rigid surface: the contact reach must be > 0 m");
    lo_ = hi_ = vertex(0);
    for (std::size_t k = 1; k < nv; ++k) {
      lo_ = lo_.cwiseMin(vertex(k));
      hi_ = hi_.cwiseMax(vertex(k));
    }
    lo_ -= V3::Constant(reach_);
    hi_ += V3::Constant(reach_);
    // Cells of the reach, or coarser for a surface of over 256 reaches across (a cell then holds the
    // triangles within reach of any of its points: still every one a query can find).
    cell_ = std::max(reach_, (hi_ - lo_).maxCoeff() / 256.0);
    for (int a = 0; a < 3; ++a)
      dims_[a] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil((hi_(a) - lo_(a)) / cell_)));
    // Two passes (count, fill) over each triangle's cells: a CSR of triangles per cell.
    offset_.assign(static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]) + 1, 0);
    std::vector<std::size_t> fill;
    for (int pass = 0; pass < 2; ++pass) {
      if (pass) {
        fill.assign(offset_.begin(), offset_.end() - 1);
        index_.resize(offset_.back());
      }
      for (std::size_t f = 0; f < nf; ++f) {
        V3 a = vertex(face(f, 0)), b = a;
        for (int k = 1; k < 3; ++k) {
          a = a.cwiseMin(vertex(face(f, k)));
          b = b.cwiseMax(vertex(face(f, k)));
        }
        std::int64_t c0[3], c1[3];
        for (int d = 0; d < 3; ++d) {
          c0[d] = cell_of(a(d) - reach_, d);
          c1[d] = cell_of(b(d) + reach_, d);
        }
        for (std::int64_t i = c0[0]; i <= c1[0]; ++i)
          for (std::int64_t j = c0[1]; j <= c1[1]; ++j)
            for (std::int64_t k = c0[2]; k <= c1[2]; ++k) {
              const std::size_t cell = static_cast<std::size_t>((i * dims_[1] + j) * dims_[2] + k);
              if (pass) index_[fill[cell]++] = static_cast<std::uint32_t>(f);
              else ++offset_[cell + 1];
            }
      }
      if (!pass)
        for (std::size_t c = 1; c < offset_.size(); ++c) offset_[c] += offset_[c - 1];
    }
  }

  /// The nearest point of the surface to x if it lies within the reach: d, the signed distance
  /// (m, > 0 on the normals' side), and n, the unit direction in which a particle there is pushed.
  bool nearest(const V3& x, double& d, V3& n) const {
    if ((x.array() < lo_.array()).any() || (x.array() >= hi_.array()).any()) return false;
    std::size_t cell = 0;
    for (int a = 0; a < 3; ++a) cell = cell * static_cast<std::size_t>(dims_[a]) + static_cast<std::size_t>(cell_of(x(a), a));
    double best = reach_ * reach_;
    std::size_t found = ~std::size_t{0};
    V3 closest = V3::Zero();
    for (std::size_t q = offset_[cell]; q < offset_[cell + 1]; ++q) {  // in index order: deterministic ties
      const std::size_t f = index_[q];
      const V3 c = closest_on_triangle(x, vertex(face(f, 0)), vertex(face(f, 1)), vertex(face(f, 2)));
      const double r2 = (x - c).squaredNorm();
      if (r2 < best) { best = r2; found = f; closest = c; }
    }
    if (found == ~std::size_t{0}) return false;
    const V3 a = vertex(face(found, 0));
    const V3 normal = (vertex(face(found, 1)) - a).cross(vertex(face(found, 2)) - a).normalized();
    const V3 off = x - closest;
    const double r = off.norm();
    const double side = off.dot(normal) < 0.0 ? -1.0 : 1.0;
    d = side * r;
    n = r > 0.0 ? (side / r) * off : normal;
    return true;
  }
  double reach() const { return reach_; }
  const std::vector<double>& vertices() const { return vertices_; }
  const std::vector<std::int64_t>& faces() const { return faces_; }

 private:
  V3 vertex(std::int64_t k) const { return V3(vertices_[3 * k], vertices_[3 * k + 1], vertices_[3 * k + 2]); }
  std::int64_t face(std::size_t f, int k) const { return faces_[3 * f + k]; }
  std::int64_t cell_of(double v, int a) const {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((v - lo_(a)) / cell_)), 0, dims_[a] - 1);
  }
  // The point of triangle abc nearest p (Ericson, Real-Time Collision Detection, 5.1.5): by the
  // Voronoi region of p, a vertex, an edge or the face.
  static V3 closest_on_triangle(const V3& p, const V3& a, const V3& b, const V3& c) {
    const V3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) return a;
    const V3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
    const V3 cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
  }

  std::vector<double> vertices_;
  std::vector<std::int64_t> faces_;
  double reach_, cell_ = 0.0;
  V3 lo_, hi_;
  std::int64_t dims_[3] = {1, 1, 1};
  std::vector<std::size_t> offset_;
  std::vector<std::uint32_t> index_;
};

}  // namespace sphimpact
