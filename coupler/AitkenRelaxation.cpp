#include "coupler/AitkenRelaxation.hpp"

#include <algorithm>
#include <cmath>

#include "common/Checkpoint.hpp"
#include "common/Error.hpp"
#include "common/Log.hpp"

namespace pfsi::coupler {

/// True at the 1st, 10th, 100th, ... occurrence: warnings about a repeated event without flooding the log.
bool logThisOccurrence(long count) {
  while (count % 10 == 0) count /= 10;
  return count == 1;
}

double aitkenFactor(double omegaPrevious, const Eigen::VectorXd& residualPrevious, const Eigen::VectorXd& residual) {
  const Eigen::VectorXd delta = residual - residualPrevious;
  const double denominator = delta.squaredNorm();
  if (denominator == 0.0) return omegaPrevious;
  const double omega = -omegaPrevious * residualPrevious.dot(delta) / denominator;
  return std::isfinite(omega) ? omega : omegaPrevious;
}

double aitkenFirstIterationFactor(double omega0, double omegaPrevious) {
  if (omegaPrevious == 0.0 || !std::isfinite(omegaPrevious)) return omega0;
  return std::copysign(std::min(omega0, std::abs(omegaPrevious)), omegaPrevious);
}

AitkenRelaxation::AitkenRelaxation(double omega0, double omegaMax)
    : m_omega0(omega0), m_omegaMax(omegaMax), m_omega(omega0), m_omegaAccepted(omega0) {}

void AitkenRelaxation::beginStep() {
  m_iteration = 0;
  m_omega = m_omegaAccepted;
}

Eigen::VectorXd AitkenRelaxation::update(const Eigen::VectorXd& x, const Eigen::VectorXd& xTilde) {
  PFSI_REQUIRE_EQUAL(x.size(), xTilde.size());
  Eigen::VectorXd residual = xTilde - x;
  m_omega = m_iteration == 0 ? aitkenFirstIterationFactor(m_omega0, m_omega)
                             : aitkenFactor(m_omega, m_previousResidual, residual);
  if (m_omegaMax > 0.0 && std::abs(m_omega) > m_omegaMax) {
    const double unclamped = m_omega;
    m_omega = std::copysign(m_omegaMax, m_omega);
    if (logThisOccurrence(++m_clamps))
      logWarning("aitken: omega " + std::to_string(unclamped) + " clamped to " + std::to_string(m_omega) +
                 " by coupling.omega_max (" + std::to_string(m_clamps) + " clamp" + (m_clamps > 1 ? "s" : "") +
                 " so far)");
  }
  ++m_iteration;
  Eigen::VectorXd next = x + m_omega * residual;
  m_previousResidual = std::move(residual);
  return next;
}

void AitkenRelaxation::archive(Archive& a) {
  a.io("aitken.omega", m_omega);
  a.io("aitken.omega_accepted", m_omegaAccepted);
  a.io("aitken.clamps", m_clamps);
}

void AitkenRelaxation::acceptStep() { m_omegaAccepted = m_omega; }

void AitkenRelaxation::rejectStep() { m_omega = m_omegaAccepted; }

}  // namespace pfsi::coupler
