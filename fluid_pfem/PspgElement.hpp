#pragma once
// The P1/P1 PSPG triangle of the Lagrangian incompressible Navier-Stokes equations, backward Euler in time
// (docs/fluid.md "Theory"; Tezduyar 1992; Cerquaglia et al. 2017 §2). Pure functions: tests call them directly.
//
// Element unknowns, in this order: [v0x, v0y, v1x, v1y, v2x, v2y, p0, p1, p2].
// Momentum rows (node a, direction i), lumped mass:
//   rho A/3 (v_a - v_n,a)/dt + sum_b K_(ai)(bj) v_bj - (A/3) dN_a/dx_i sum_b p_b = rho g_i A/3
// with K = A B^T D B, D = mu diag(2, 2, 1) (the 2 mu eps(v):eps(w) viscous form).
// Continuity rows (node b), multiplied by -1 so that the divergence block is the transpose of the gradient:
//   -(A/3) sum_a dN_a/dx_i v_ai - tau (A/3) dN_b/dx_i sum_a (v_ai - v_n,ai)/dt - (tau/rho) A grad N_b . grad p
//     = -tau A grad N_b . g

#include <Eigen/Core>
#include <array>

#include "fluid_pfem/Particles.hpp"

namespace pfsi::fluid {

using ElementMatrix = Eigen::Matrix<double, 9, 9>;
using ElementVector = Eigen::Matrix<double, 9, 1>;

/// Area and shape-function gradients of a linear triangle.
struct TriangleGeometry {
  double area = 0;                    ///< signed: > 0 for counter-clockwise nodes
  Eigen::Matrix<double, 3, 2> gradN;  ///< row a = grad N_a (constant over the element)
};

/// Area A = ((x1 - x0) x (x2 - x0)) / 2 and gradients grad N_a = (-d_y, d_x) / (2A) with
/// d = x_{a+2} - x_{a+1} (indices mod 3). Gradients are left zero when A == 0.
TriangleGeometry triangleGeometry(const Vec2& x0, const Vec2& x1, const Vec2& x2);

/// Element size from the area: h = sqrt(4A/pi), the diameter of the disc of the same area.
double elementSize(double area);

/// PSPG parameter (docs/references.md §4.2): tau = [ (2/dt)^2 + (2|u|/h)^2 + 9 (4 mu / (rho h^2))^2 ]^(-1/2), seconds.
double pspgTau(double dt, double speed, double h, double density, double viscosity);

/// Material and step data of one element.
struct ElementParameters {
  double density = 1000;  ///< rho, kg/m^3
  double viscosity = 0;   ///< mu, Pa s
  double dt = 1e-3;       ///< s
  double tau = 0;         ///< PSPG parameter, s
  Vec2 gravity{0, 0};     ///< m/s^2
  /// > 0: the element's mass (kg/m) in the lumped inertia and gravity instead of density * A (a compressible body:
  /// rho A at the start of the step, which the step conserves; docs/fluid.md "Compressibility").
  double mass = 0;
};

/// Linear element system A_e [v; p] = f_e of the equations above, on geometry `g`, with the velocities at
/// the start of the step `vPrevious` (the inertia and PSPG history terms; at free-slip wall particles the solver
/// passes the wall's normal velocity plus the neighbouring fluid's tangential velocity, see PspgSolver).
/// Only the effects the element has are formed: no viscous block when mu = 0, no gravity terms when g = 0 (the
/// entries are then exactly what the full form would give: zeros). `viscous` and `gravity` say which were formed
/// (the solver counts them: `fluid_viscous_element_evaluations`, `fluid_gravity_element_evaluations`).
struct ElementSystem {
  ElementMatrix matrix;
  ElementVector rhs;
  bool viscous = false;
  bool gravity = false;
};
ElementSystem pspgElementSystem(const TriangleGeometry& g, const ElementParameters& params,
                                const std::array<Vec2, 3>& vPrevious);

/// Consistent nodal loads of a uniform pressure p on a boundary edge a -> b whose outward normal is
/// n = (dy, -dx)/L (edge traversed with the fluid on its left): each node gets -p n L / 2.
Vec2 edgePressureLoad(const Vec2& a, const Vec2& b, double pressure);

}  // namespace pfsi::fluid
