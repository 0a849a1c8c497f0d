#include "fluid_pfem/Eos.hpp"

#include <algorithm>
#include <cmath>

#include "common/Error.hpp"

namespace pfsi::fluid {

namespace {

/// The floored argument 1 + K0' p / K0 >= 0.1 of the law.
double stretch(const Eos& e, double p) { return std::max(1 + e.K0prime * p / e.K0, 0.1); }

}  // namespace

Eos readEos(const JsonView& v, double rho0) {
  Eos e;
  e.rho0 = rho0;
  const std::string type = v.choice("type", {"tait", "murnaghan"});
  if (type == "tait") {
    v.allowOnly({"type", "K0", "K0_prime"});
    e.K0 = v.number("K0", Range::positive());
    e.K0prime = v.number("K0_prime", Range::closed(1, 20));
  } else {
    v.allowOnly({"type", "B", "gamma"});
    const double B = v.number("B", Range::positive());
    e.K0prime = v.number("gamma", Range::closed(1, 20));
    e.K0 = B * e.K0prime;
  }
  return e;
}

double eosPressure(const Eos& e, double rho) { return e.K0 / e.K0prime * (std::pow(rho / e.rho0, e.K0prime) - 1); }

double eosDensity(const Eos& e, double p) { return e.rho0 * std::pow(stretch(e, p), 1 / e.K0prime); }

double eosLogDensity(const Eos& e, double p) { return std::log(stretch(e, p)) / e.K0prime; }

double eosBulkModulus(const Eos& e, double p) { return e.K0 * stretch(e, p); }

double eosSoundSpeed(const Eos& e, double p) { return std::sqrt(eosBulkModulus(e, p) / eosDensity(e, p)); }

HugoniotState eosHugoniot(const Eos& e, double speed) {
  HugoniotState s;
  const double v = std::abs(speed);
  if (!e.compressible() || v == 0) {
    s.density = e.rho0;
    s.shockSpeed = e.compressible() ? std::sqrt(e.K0 / e.rho0) : 0;
    return s;
  }
  // f(mu) = p(rho0 mu) - rho0 v^2 mu / (mu - 1), mu = rho1 / rho0 > 1: negative near 1, positive for large mu.
  auto f = [&](double mu) { return eosPressure(e, e.rho0 * mu) - e.rho0 * v * v * mu / (mu - 1); };
  double lo = 1 + 1e-12, hi = 2;
  while (f(hi) < 0 && hi < 1e3) hi = 1 + 2 * (hi - 1);
  for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0 ? lo : hi) = mid;
  }
  const double mu = 0.5 * (lo + hi);
  s.density = e.rho0 * mu;
  s.shockSpeed = v * mu / (mu - 1);
  s.pressure = e.rho0 * s.shockSpeed * v;
  return s;
}

}  // namespace pfsi::fluid
