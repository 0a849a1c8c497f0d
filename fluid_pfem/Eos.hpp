#pragma once
// Barotropic equation of state of a weakly compressible fluid body (docs/fluid.md "Compressibility"):
// Tait-Murnaghan p = K0/K0' ((rho/rho0)^K0' - 1), bulk modulus K(p) = rho dp/drho = K0 + K0' p. Murnaghan's form
// p = B ((rho/rho0)^gamma - 1) (Wilbeck's bird fit B = 128 MPa, gamma = 7.98) is the same law with K0 = B gamma,
// K0' = gamma. Pure functions: tests call them directly.

#include <string>

#include "common/Json.hpp"

namespace pfsi::fluid {

struct Eos {
  double rho0 = 0;     ///< reference density (the body's `density`), kg/m^3
  double K0 = 0;       ///< bulk modulus at p = 0, Pa; 0 = incompressible (no EOS)
  double K0prime = 0;  ///< dK/dp, dimensionless
  bool compressible() const { return K0 > 0; }
};

/// Read a body's `eos` object (`{"type": "tait", "K0", "K0_prime"}` or `{"type": "murnaghan", "B", "gamma"}`);
/// throws InputError naming the field (K0, B > 0; K0_prime, gamma in [1, 20]).
Eos readEos(const JsonView& eos, double rho0);

/// p(rho) = K0/K0' ((rho/rho0)^K0' - 1), Pa.
double eosPressure(const Eos& eos, double rho);
/// rho(p) = rho0 (1 + K0' p / K0)^(1/K0'); p is floored at -0.9 K0/K0' (the law's cavitation limit is -K0/K0').
double eosDensity(const Eos& eos, double p);
/// ln(rho(p) / rho0) = ln(1 + K0' p / K0) / K0' (same floor): the continuity equation's d ln rho / dt = -div v.
double eosLogDensity(const Eos& eos, double p);
/// K(p) = K0 + K0' p (same floor), Pa.
double eosBulkModulus(const Eos& eos, double p);
/// c(p) = sqrt(K(p) / rho(p)), m/s.
double eosSoundSpeed(const Eos& eos, double p);

/// The Rankine-Hugoniot state behind a shock that brings fluid moving at `speed` to rest against a rigid wall:
/// rho0 u_s = rho1 (u_s - v) (mass), p1 = rho0 u_s v (momentum), p1 = p(rho1) (the EOS). Solved for rho1 by
/// bisection (Courant & Friedrichs 1948, ch. III; docs/references.md).
struct HugoniotState {
  double shockSpeed = 0;  ///< u_s, in the frame of the unshocked fluid, m/s
  double density = 0;     ///< rho1, kg/m^3
  double pressure = 0;    ///< p1 = P_H, Pa
};
HugoniotState eosHugoniot(const Eos& eos, double speed);

}  // namespace pfsi::fluid
