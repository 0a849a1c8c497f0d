#include "solid_fem/MaterialsJ2.hpp"

#include <atomic>
#include <cmath>

#include "solid_fem/Kinematics.hpp"

namespace pfsi::solid {

double Hardening::yieldStress(double ep) const {
  double value = initialYieldStress + modulus * ep;
  if (kind == Kind::Saturation) value += (saturationStress - initialYieldStress) * (1.0 - std::exp(-exponent * ep));
  return value;
}

double Hardening::slope(double ep) const {
  double value = modulus;
  if (kind == Kind::Saturation) value += (saturationStress - initialYieldStress) * exponent * std::exp(-exponent * ep);
  return value;
}

PrincipalReturn principalReturnMap(const ElasticConstants& elastic, const Hardening& hardening,
                                   const Eigen::Vector3d& trialLogStrain, double plasticStrainAtStart) {
  const double mu = elastic.shearModulus, kappa = elastic.bulkModulus;
  const Eigen::Matrix3d ones = Eigen::Matrix3d::Constant(1.0);
  const Eigen::Matrix3d deviatoric = Eigen::Matrix3d::Identity() - ones / 3.0;
  const double volumetric = trialLogStrain.sum();
  const Eigen::Vector3d trialDeviator = 2.0 * mu * (trialLogStrain - Eigen::Vector3d::Constant(volumetric / 3.0));
  const double trialNorm = trialDeviator.norm();
  const double trialEquivalent = std::sqrt(1.5) * trialNorm;

  PrincipalReturn out;
  out.tangent = kappa * ones + 2.0 * mu * deviatoric;
  out.kirchhoff = trialDeviator + Eigen::Vector3d::Constant(kappa * volumetric);
  out.elasticLogStrain = trialLogStrain;
  if (trialEquivalent <= hardening.yieldStress(plasticStrainAtStart)) return out;

  // Newton on g(dg) = q_tr - 3 mu dg - sigma_y(ep_n + dg): g is convex and decreasing for linear and Voce
  // hardening, so iterates from dg = 0 increase monotonically to the root.
  double dg = 0.0;
  const double scale = hardening.initialYieldStress;
  out.converged = false;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const double g = trialEquivalent - 3.0 * mu * dg - hardening.yieldStress(plasticStrainAtStart + dg);
    if (std::abs(g) <= 1e-13 * scale) {
      out.converged = true;
      break;
    }
    dg += g / (3.0 * mu + hardening.slope(plasticStrainAtStart + dg));
  }
  if (!out.converged || !std::isfinite(dg)) return out;

  const Eigen::Vector3d direction = trialDeviator / trialNorm;
  const double factor = 1.0 - 3.0 * mu * dg / trialEquivalent;
  const double slope = hardening.slope(plasticStrainAtStart + dg);
  out.plasticMultiplier = dg;
  out.kirchhoff = factor * trialDeviator + Eigen::Vector3d::Constant(kappa * volumetric);
  out.elasticLogStrain = trialLogStrain - dg * std::sqrt(1.5) * direction;
  out.tangent = kappa * ones + 2.0 * mu * factor * deviatoric +
                6.0 * mu * mu * (dg / trialEquivalent - 1.0 / (3.0 * mu + slope)) * direction * direction.transpose();
  return out;
}

namespace {
std::atomic<std::uint64_t> g_returnMapCalls{0};
}  // namespace

std::uint64_t returnMapCalls() { return g_returnMapCalls.load(std::memory_order_relaxed); }

StressResult J2Plasticity::respond(const Mat3& F, const MaterialState& old) const {
  const Mat3 FnInverse = old.deformationGradient.inverse();
  const Mat3 plasticInverse = FnInverse * old.elasticLeftCauchyGreen * FnInverse.transpose();  // C_p,n^{-1}
  const PlaneSpectral spectral = planeSpectralDecomposition(F * plasticInverse * F.transpose());
  const Eigen::Vector3d& x = spectral.values;
  const Eigen::Vector3d trialLogStrain = 0.5 * x.array().log().matrix();
  g_returnMapCalls.fetch_add(1, std::memory_order_relaxed);
  const PrincipalReturn local = principalReturnMap(m_elastic, m_hardening, trialLogStrain, old.equivalentPlasticStrain);

  StressResult r;
  r.updated = old;
  if (!local.converged) {
    r.status = SolveStatus::NotFinite;
    return r;
  }
  // t_a(x) = tau_a(eps(x)), eps_b = ln(x_b)/2: dt_a/dx_b = D_ab / (2 x_b).
  Eigen::Matrix3d dtdx;
  for (int b = 0; b < 3; ++b) dtdx.col(b) = local.tangent.col(b) / (2.0 * x(b));
  r.kirchhoff = fromPrincipal(spectral, local.kirchhoff);
  r.tangent = isotropicFunctionTangent(spectral, local.kirchhoff, dtdx, F, plasticInverse);

  const Eigen::Vector3d& elasticStrain = local.elasticLogStrain;
  const double volumetric = elasticStrain.sum();
  const Eigen::Vector3d deviator = elasticStrain - Eigen::Vector3d::Constant(volumetric / 3.0);
  r.strainEnergyDensity =
      m_elastic.shearModulus * deviator.squaredNorm() + 0.5 * m_elastic.bulkModulus * volumetric * volumetric;

  r.updated.deformationGradient = F;
  if (local.plasticMultiplier > 0.0) {
    const double ep = old.equivalentPlasticStrain + local.plasticMultiplier;
    r.updated.equivalentPlasticStrain = ep;
    r.updated.plasticDissipation += m_hardening.yieldStress(ep) * local.plasticMultiplier;
    r.updated.elasticLeftCauchyGreen = fromPrincipal(spectral, (2.0 * elasticStrain).array().exp().matrix());
  } else {
    r.updated.elasticLeftCauchyGreen = F * plasticInverse * F.transpose();
  }
  return r;
}

}  // namespace pfsi::solid
