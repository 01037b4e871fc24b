#pragma once
// Equations of state p(rho, e) as small value types (pressure positive in compression, Pa).
// They are pure functions of the material point, so they can be tested alone.
#include <cmath>

namespace sphimpact {

/// Linear: p = K (rho / rho0 - 1), K the bulk modulus (Pa).
struct LinearEos {
  double rho0 = 0.0;  // kg/m^3
  double K = 0.0;     // Pa
  double pressure(double rho, double /*e*/) const { return K * (rho / rho0 - 1.0); }
  double dp_drho(double /*rho*/, double /*e*/) const { return K / rho0; }
};

/// Mie-Grueneisen with a linear Us-up Hugoniot (shock speed Us = C + S up):
///   eta = rho/rho0 - 1,  pH = a0 eta + b0 eta^2 + c0 eta^3 (eta > 0), a0 eta (eta <= 0),
///   a0 = rho0 C^2, b0 = a0 (1 + 2 (S - 1)), c0 = a0 (2 (S - 1) + 3 (S - 1)^2),
///   p = (1 - Gamma eta / 2) pH + Gamma rho0 e   (Gamma rho = Gamma0 rho0 for constant Gamma rho).
struct MieGruneisenEos {
  double rho0 = 0.0;   // kg/m^3
  double C = 0.0;      // m/s, bulk sound speed
  double S = 0.0;      // slope of the Us-up Hugoniot
  double Gamma = 0.0;  // Grueneisen parameter at rho0
  double pressure(double rho, double e) const {
    const double eta = rho / rho0 - 1.0, a0 = rho0 * C * C;
    const double s1 = S - 1.0;
    const double pH = eta > 0.0 ? eta * (a0 + eta * (a0 * (1.0 + 2.0 * s1) + eta * a0 * (2.0 * s1 + 3.0 * s1 * s1)))
                                : a0 * eta;
    return (1.0 - 0.5 * Gamma * eta) * pH + Gamma * rho0 * e;
  }
  double dp_drho(double rho, double e) const {
    // Central difference: exact enough for a Newton slope and for the sound speed.
    const double d = 1e-7 * rho0;
    return (pressure(rho + d, e) - pressure(rho - d, e)) / (2.0 * d);
  }
};

}  // namespace sphimpact
