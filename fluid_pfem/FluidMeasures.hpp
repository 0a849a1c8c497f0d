#pragma once
// Integral measures of the fluid state on its mesh (docs/fluid.md "Outputs and metrics"): lumped nodal masses,
// area, mass, momentum, kinetic energy; pressure probes and the front position. Pure functions.

#include <vector>

#include "fluid_pfem/PspgSolver.hpp"

namespace pfsi::fluid {

/// Lumped nodal masses m_a = sum over kept triangles e touching a of rho_e A_e / 3 (zero off the mesh).
std::vector<double> lumpedMasses(const Particles& particles, const FluidMesh& mesh,
                                 const std::vector<FluidProperties>& bodies);

/// Integral measures: area = sum A_e, mass = sum rho_e A_e, momentum P = sum m_a v_a,
/// kinetic energy K = 1/2 sum m_a |v_a|^2, first mass moment S = sum m_a x_a (the gravity potential relative to a
/// reference state is -g . (S - S_ref)).
struct FluidTotals {
  double area = 0;
  double mass = 0;
  Vec2 momentum{0, 0};
  double kineticEnergy = 0;
  Vec2 massMoment{0, 0};
};
FluidTotals fluidTotals(const Particles& particles, const FluidMesh& mesh, const std::vector<FluidProperties>& bodies);

/// Viscous dissipation rate sum_e A_e 2 mu_e eps(v):eps(v) (W/m) of the P1 velocities `v` on the kept triangles
/// placed at `x` (the discrete counterpart of the momentum equations' viscous form v^T K v).
double viscousPower(const Particles& particles, const FluidMesh& mesh, const std::vector<FluidProperties>& bodies,
                    const std::vector<Vec2>& x, const std::vector<Vec2>& v);

/// Pressure at `point` interpolated linearly in the kept triangle that contains it; NaN when no triangle does.
double interpolatePressure(const Particles& particles, const FluidMesh& mesh, const Vec2& point);

/// Index of the particle of wall `wall` nearest to `point`, -1 if the wall has no particle.
int nearestWallParticle(const Particles& particles, int wall, const Vec2& point);

/// Front position max over meshed fluid particles of (x_a - origin) . direction; NaN when none is meshed.
double frontPosition(const Particles& particles, const FluidMesh& mesh, const Vec2& origin, const Vec2& direction);

}  // namespace pfsi::fluid
