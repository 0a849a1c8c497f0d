#pragma once
// Finite-strain J2 elasto-plasticity with isotropic hardening: Simo's hyperelastic-based multiplicative model
// with the return map on logarithmic principal stretches (Simo 1992, CMAME 99; Simo & Hughes 1998, Ch. 9;
// de Souza Neto et al. 2008, Ch. 14). Why this choice: docs/solid-theory.md.

#include <cstdint>
#include <string>

#include "solid_fem/Material.hpp"
#include "solid_fem/MaterialsElastic.hpp"

namespace pfsi::solid {

/// Isotropic hardening law sigma_y(ep) of the equivalent plastic strain ep:
///   linear:     sigma_y = sigma_y0 + H ep
///   saturation: sigma_y = sigma_y0 + H ep + (sigma_inf - sigma_y0)(1 - exp(-delta ep))   (linear + Voce)
struct Hardening {
  enum class Kind { Linear, Saturation };
  Kind kind = Kind::Linear;
  double initialYieldStress = 0.0;  ///< sigma_y0, Pa
  double modulus = 0.0;             ///< H, Pa
  double saturationStress = 0.0;    ///< sigma_inf, Pa (saturation only)
  double exponent = 0.0;            ///< delta (saturation only)
  /// sigma_y(ep), Pa.
  double yieldStress(double ep) const;
  /// d sigma_y / d ep, Pa.
  double slope(double ep) const;
};

/// Result of the principal-axes return map.
struct PrincipalReturn {
  bool converged = true;
  Eigen::Vector3d kirchhoff = Eigen::Vector3d::Zero();         ///< principal Kirchhoff stresses tau_a
  Eigen::Matrix3d tangent = Eigen::Matrix3d::Zero();           ///< d tau_a / d eps_trial_b (algorithmic)
  Eigen::Vector3d elasticLogStrain = Eigen::Vector3d::Zero();  ///< eps_e,a at the end of the step
  double plasticMultiplier = 0.0;                              ///< delta gamma = increment of ep
};

/// Radial return of the Hencky law tau = kappa tr(eps) 1 + 2 mu dev(eps) in principal logarithmic strains
/// (de Souza Neto et al. 2008, Ch. 14, reusing the small-strain
/// von Mises return of their Ch. 7): s_tr = 2 mu dev(eps_tr), q_tr = sqrt(3/2)|s_tr|;
/// if q_tr <= sigma_y(ep_n): elastic; else solve q_tr - 3 mu dg - sigma_y(ep_n + dg) = 0 (Newton) and
/// s = (1 - 3 mu dg / q_tr) s_tr, eps_e = eps_tr - dg sqrt(3/2) s_tr / |s_tr|. Consistent tangent (their eq. 7.120):
///   D = kappa 1(x)1 + 2 mu (1 - 3 mu dg / q_tr) I_dev + 6 mu^2 (dg / q_tr - 1 / (3 mu + H')) N(x)N, N = s_tr/|s_tr|.
PrincipalReturn principalReturnMap(const ElasticConstants& elastic, const Hardening& hardening,
                                   const Eigen::Vector3d& trialLogStrain, double plasticStrainAtStart);

/// Calls of principalReturnMap by J2Plasticity::respond in this process so far (solid summary
/// `solid_return_map_calls`: zero for a run whose materials are all elastic, docs/effects.md).
std::uint64_t returnMapCalls();

class J2Plasticity final : public Material {
 public:
  J2Plasticity(ElasticConstants elastic, Hardening hardening, double density)
      : m_elastic(elastic), m_hardening(hardening), m_density(density) {}
  /// Trial b_e = f b_e,n f^T with f = F F_n^{-1} (= F C_p,n^{-1} F^T); eps_tr = ln(x_a)/2 of its eigenvalues;
  /// principalReturnMap; tau = sum tau_a n_a n_a; b_e = sum exp(2 eps_e,a) n_a n_a (same eigenvectors);
  /// ep += dg; dissipation += sigma_y(ep_{n+1}) dg (plastic work per unit reference volume);
  /// psi = mu |dev eps_e|^2 + kappa/2 (tr eps_e)^2. Tangent: d tau/dF through b_e,trial (Kinematics.hpp).
  StressResult respond(const Mat3& F, const MaterialState& old) const override;
  bool isPlastic() const override { return true; }
  double density() const override { return m_density; }
  double waveSpeed() const override { return m_elastic.waveSpeed(m_density); }
  std::string name() const override { return "j2_plastic"; }
  const Hardening& hardening() const { return m_hardening; }

 private:
  ElasticConstants m_elastic;
  Hardening m_hardening;
  double m_density;
};

}  // namespace pfsi::solid
