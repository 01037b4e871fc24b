#pragma once
// SPH smoothing kernels as small value types. They are template parameters of the pair loops, so
// W and dW inline into them: no virtual call, no branch on the kernel name per pair.
//
// Every kernel is W(r, h) = sigma_d / h^d * w(q), q = r / h, with compact support q < support().
// dW returns dW/dr (a scalar; the gradient is dW * r_vec / r). Normalisations are chosen so that
// the integral of W over R^d is 1; the tests check it numerically in 1D, 2D and 3D.
// q = r * (1 / h) and sigma / h^d are written so that, inlined into a pair loop with h fixed, the
// compiler hoists the divisions out of the loop (a division per pair is ~15 cycles of latency).
#include <algorithm>
#include <cmath>
#include <string>

namespace sphimpact {

constexpr double kPi = 3.14159265358979323846;

/// x^N for a small non-negative integer N by repeated multiplication: std::pow(double, int) calls
/// the general libm pow, far dearer in the pair loops.
template <int N>
constexpr double ipow(double x) {
  static_assert(N >= 0, "non-negative powers only");
  if constexpr (N == 0) return 1.0;
  else return ipow<N - 1>(x) * x;
}

/// Cubic B-spline M4 (Monaghan & Lattanzio 1985), support 2h.
///   w(q) = 1 - 3/2 q^2 + 3/4 q^3 (0<=q<1),  1/4 (2-q)^3 (1<=q<2),  0 otherwise.
///   sigma_1 = 2/3, sigma_2 = 10/(7 pi), sigma_3 = 1/pi.
template <int Dim>
struct CubicSpline {
  static constexpr double support() { return 2.0; }
  static constexpr double sigma() {
    return Dim == 1 ? 2.0 / 3.0 : (Dim == 2 ? 10.0 / (7.0 * kPi) : 1.0 / kPi);
  }
  // Branch-free: with t = (2 - q)+ and u = (1 - q)+, w = (t^3 - 4 u^3) / 4 and dw/dq = -3/4 (t^2 - 4 u^2)
  // (the B-spline as a sum of truncated powers). Which piece a pair falls in is unpredictable, and a
  // mispredicted branch per pair costs more than the extra terms.
  static double W(double r, double h) {
    const double q = r * (1.0 / h), f = sigma() / ipow<Dim>(h);
    const double t = std::max(2.0 - q, 0.0), u = std::max(1.0 - q, 0.0);
    return 0.25 * f * (t * t * t - 4.0 * u * u * u);
  }
  static double dW(double r, double h) {
    const double q = r * (1.0 / h), f = sigma() / ipow<Dim + 1>(h);
    const double t = std::max(2.0 - q, 0.0), u = std::max(1.0 - q, 0.0);
    return -0.75 * f * (t * t - 4.0 * u * u);
  }
};

/// Wendland C2 (Wendland 1995; Dehnen & Aly 2012), support 2h.
///   1D: w(q) = (1 - q/2)^3 (1.5 q + 1),  sigma_1 = 5/8
///   2D, 3D: w(q) = (1 - q/2)^4 (2 q + 1),  sigma_2 = 7/(4 pi), sigma_3 = 21/(16 pi)
template <int Dim>
struct WendlandC2 {
  static constexpr double support() { return 2.0; }
  static constexpr double sigma() {
    return Dim == 1 ? 5.0 / 8.0 : (Dim == 2 ? 7.0 / (4.0 * kPi) : 21.0 / (16.0 * kPi));
  }
  // Branch-free: t = (1 - q/2)+ vanishes outside the support.
  static double W(double r, double h) {
    const double q = r * (1.0 / h);
    const double t = std::max(1.0 - 0.5 * q, 0.0), f = sigma() / ipow<Dim>(h);
    if constexpr (Dim == 1) return f * t * t * t * (1.5 * q + 1.0);
    else return f * t * t * t * t * (2.0 * q + 1.0);
  }
  static double dW(double r, double h) {
    const double q = r * (1.0 / h);
    const double t = std::max(1.0 - 0.5 * q, 0.0), f = sigma() / ipow<Dim + 1>(h);
    // d/dq: 1D -3 q t^2;  2D/3D -5 q t^3.
    if constexpr (Dim == 1) return f * (-3.0 * q * t * t);
    else return f * (-5.0 * q * t * t * t);
  }
};

/// Quintic spline M6 (Schoenberg 1946; Morris 1996), support 3h.
///   w(q) = (3-q)^5 - 6 (2-q)^5 + 15 (1-q)^5, terms dropped where their bracket is negative.
///   sigma_1 = 1/120, sigma_2 = 7/(478 pi), sigma_3 = 1/(120 pi).
template <int Dim>
struct QuinticSpline {
  static constexpr double support() { return 3.0; }
  static constexpr double sigma() {
    return Dim == 1 ? 1.0 / 120.0 : (Dim == 2 ? 7.0 / (478.0 * kPi) : 1.0 / (120.0 * kPi));
  }
  // Branch-free truncated powers: a = (3 - q)+, b = (2 - q)+, c = (1 - q)+.
  static double W(double r, double h) {
    const double q = r * (1.0 / h);
    const double a = std::max(3.0 - q, 0.0), b = std::max(2.0 - q, 0.0), c = std::max(1.0 - q, 0.0);
    const double a2 = a * a, b2 = b * b, c2 = c * c;
    return sigma() / ipow<Dim>(h) * (a2 * a2 * a - 6.0 * b2 * b2 * b + 15.0 * c2 * c2 * c);
  }
  static double dW(double r, double h) {
    const double q = r * (1.0 / h);
    const double a = std::max(3.0 - q, 0.0), b = std::max(2.0 - q, 0.0), c = std::max(1.0 - q, 0.0);
    const double a2 = a * a, b2 = b * b, c2 = c * c;
    return sigma() / ipow<Dim + 1>(h) * (-5.0 * a2 * a2 + 30.0 * b2 * b2 - 75.0 * c2 * c2);
  }
};

/// The kernels known by name; `with_kernel` turns a run-time name into a compile-time type.
enum class KernelKind { CubicSpline, WendlandC2, Quintic };

/// One row per kernel: its name (the solver option's choice, the bindings' and the Python tables'),
/// support radius in units of h and a one-line description. The one list of kernel names: the option
/// table, `_core.kernel_table()` and the Python choices are made from it. Adding a kernel: its struct
/// above, a KernelKind entry, a row here and a case in `with_kernel`.
struct KernelInfo {
  KernelKind kind;
  const char* name;
  double support;
  const char* doc;
};

inline constexpr KernelInfo kernel_table[] = {
    {KernelKind::CubicSpline, "cubic_spline", CubicSpline<2>::support(), "M4 cubic B-spline (Monaghan & Lattanzio 1985)"},
    {KernelKind::WendlandC2, "wendland_c2", WendlandC2<2>::support(), "Wendland C2 (Wendland 1995; Dehnen & Aly 2012)"},
    {KernelKind::Quintic, "quintic", QuinticSpline<2>::support(), "M6 quintic spline (Schoenberg 1946; Morris 1996)"},
};

KernelKind kernel_kind_from_name(const std::string& name);  // throws std::invalid_argument
const char* kernel_name(KernelKind kind);

template <int Dim, class F>
decltype(auto) with_kernel(KernelKind kind, F&& f) {
  switch (kind) {
    case KernelKind::CubicSpline: return f(CubicSpline<Dim>{});
    case KernelKind::WendlandC2: return f(WendlandC2<Dim>{});
    default: return f(QuinticSpline<Dim>{});
  }
}

}  // namespace sphimpact
