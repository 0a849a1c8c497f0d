#include "fluid_pfem/FluidSimulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "common/Error.hpp"
#include "fluid_pfem/FluidMeasures.hpp"

namespace pfsi::fluid {

FluidSimulation::FluidSimulation(FluidScene scene) : m_scene(std::move(scene)) {
  for (const FluidBody& b : m_scene.geometry.bodies) m_bodies.push_back({b.density, b.viscosity});
  buildParticles(m_scene.geometry, m_state.particles);
  remesh(m_state.particles, m_state.mesh, m_scene.remesh);
  if (m_scene.nodalMassCorrection > 0) {
    // Nodal masses: rho times the nodal fluid area on the first mesh (rho h^2 for a node in no triangle).
    Particles& p = m_state.particles;
    const std::vector<double> area = nodalFluidAreas(p, m_state.mesh);
    p.mass.assign(p.size(), 0.0);
    for (std::size_t a = 0; a < p.size(); ++a) {
      if (p.isWall(a)) continue;
      const double rho = m_bodies[static_cast<std::size_t>(p.bodyId[a])].density;
      p.mass[a] = rho * (m_state.mesh.inMesh[a] ? area[a] : p.h[a] * p.h[a]);
    }
  }
  m_state.wallReactions.assign(m_state.particles.size(), Vec2::Zero());
  for (const ProbeSpec& probe : m_scene.probes)
    m_probeParticle.push_back(probe.wall >= 0 ? nearestWallParticle(m_state.particles, probe.wall, probe.point) : -1);
  for (std::size_t a = 0; a < m_state.particles.size(); ++a)
    if (m_state.particles.isWall(a) && m_scene.interfaceWalls[m_state.particles.wallId[a]])
      m_interface.push_back(static_cast<int>(a));
}

std::vector<double> nodalAreaRates(const Particles& particles, const FluidMesh& mesh,
                                   const std::vector<FluidProperties>& bodies, double relaxation, double dt) {
  std::vector<double> rate(particles.size(), 0.0);
  if (!particles.hasMass() || !(dt > 0)) return rate;
  const std::vector<double> area = nodalFluidAreas(particles, mesh);
  for (std::size_t a = 0; a < particles.size(); ++a) {
    if (particles.isWall(a) || !mesh.inMesh[a]) continue;
    const double rho = bodies[static_cast<std::size_t>(particles.bodyId[a])].density;
    rate[a] = -relaxation * (area[a] - particles.mass[a] / rho) / dt;
  }
  return rate;
}

namespace {

using TagTriple = std::array<std::int64_t, 3>;

struct FaceRecord {
  TagTriple key;  ///< sorted tags
  double area;
  bool isNew;     ///< a face of the new mesh (else of the previous one)
};

std::vector<FaceRecord> faceRecords(const Particles& p, const FluidMesh& mesh, bool isNew) {
  std::vector<FaceRecord> faces;
  faces.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    TagTriple key = {p.tag[t[0]], p.tag[t[1]], p.tag[t[2]]};
    std::sort(key.begin(), key.end());
    faces.push_back({key, signedArea(p.x[t[0]], p.x[t[1]], p.x[t[2]]), isNew});
  }
  std::sort(faces.begin(), faces.end(), [](const FaceRecord& a, const FaceRecord& b) { return a.key < b.key; });
  return faces;
}

int findRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

struct PairHash {
  std::size_t operator()(const std::pair<std::int64_t, std::int64_t>& k) const {
    return std::hash<std::int64_t>()(k.first * 1000003 + k.second);
  }
};

}  // namespace

void nodalAreaCreation(const Particles& before, const FluidMesh& meshBefore, const Particles& after,
                       const FluidMesh& meshAfter, std::vector<double>& created) {
  created.assign(after.size(), 0.0);
  const std::vector<FaceRecord> oldFaces = faceRecords(before, meshBefore, false);
  const std::vector<FaceRecord> newFaces = faceRecords(after, meshAfter, true);
  // The changed faces: in one mesh and not in the other (same tags).
  std::vector<FaceRecord> changed;
  std::size_t i = 0, j = 0;
  while (i < oldFaces.size() || j < newFaces.size()) {
    if (j == newFaces.size() || (i < oldFaces.size() && oldFaces[i].key < newFaces[j].key)) {
      changed.push_back(oldFaces[i++]);
    } else if (i == oldFaces.size() || newFaces[j].key < oldFaces[i].key) {
      changed.push_back(newFaces[j++]);
    } else {
      ++i;
      ++j;
    }
  }
  if (changed.empty()) return;
  // Patches: changed faces joined through shared edges (tag pairs).
  std::vector<int> parent(changed.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::unordered_map<std::pair<std::int64_t, std::int64_t>, int, PairHash> edgeOwner;
  edgeOwner.reserve(3 * changed.size());
  for (std::size_t f = 0; f < changed.size(); ++f) {
    const TagTriple& k = changed[f].key;
    for (const auto& e : {std::make_pair(k[0], k[1]), std::make_pair(k[1], k[2]), std::make_pair(k[0], k[2])}) {
      const auto [it, inserted] = edgeOwner.emplace(e, static_cast<int>(f));
      if (!inserted) parent[findRoot(parent, static_cast<int>(f))] = findRoot(parent, it->second);
    }
  }
  std::unordered_map<std::int64_t, int> indexOfTag;
  indexOfTag.reserve(after.size());
  for (std::size_t a = 0; a < after.size(); ++a) indexOfTag.emplace(after.tag[a], static_cast<int>(a));
  // Fluid vertices (indices after remeshing) of a face, -1 for walls and nodes that are gone.
  const auto fluidVertices = [&](const TagTriple& key, std::array<int, 3>& out) {
    int count = 0;
    for (int k = 0; k < 3; ++k) {
      const auto it = indexOfTag.find(key[k]);
      out[k] = (it != indexOfTag.end() && !after.isWall(static_cast<std::size_t>(it->second))) ? it->second : -1;
      count += out[k] >= 0 ? 1 : 0;
    }
    return count;
  };
  std::vector<double> net(changed.size(), 0.0), weightNew(changed.size(), 0.0), weightOld(changed.size(), 0.0);
  for (std::size_t f = 0; f < changed.size(); ++f) {
    const int root = findRoot(parent, static_cast<int>(f));
    net[root] += changed[f].isNew ? changed[f].area : -changed[f].area;
    std::array<int, 3> v;
    if (fluidVertices(changed[f].key, v) > 0) (changed[f].isNew ? weightNew : weightOld)[root] += changed[f].area;
  }
  // Each patch's net area goes to the fluid vertices of its new faces (A_f / n_f each), or, for a patch that only
  // lost faces, to the surviving fluid vertices of its old faces; what has neither is spread over all meshed nodes.
  double orphan = 0;
  for (std::size_t f = 0; f < changed.size(); ++f) {
    const int root = findRoot(parent, static_cast<int>(f));
    if (static_cast<int>(f) == root && !(weightNew[root] > 0) && !(weightOld[root] > 0)) orphan += net[root];
    const bool useNew = weightNew[root] > 0;
    if (changed[f].isNew != useNew) continue;
    std::array<int, 3> v;
    const int count = fluidVertices(changed[f].key, v);
    if (count == 0) continue;
    const double share = net[root] * changed[f].area / (useNew ? weightNew[root] : weightOld[root]) / count;
    for (int a : v)
      if (a >= 0) created[static_cast<std::size_t>(a)] += share;
  }
  if (orphan != 0) {
    const std::vector<double> area = nodalFluidAreas(after, meshAfter);
    const double total = std::accumulate(area.begin(), area.end(), 0.0);
    if (total > 0)
      for (std::size_t a = 0; a < after.size(); ++a) created[a] += orphan * area[a] / total;
  }
}

StepReport FluidSimulation::attemptStep(double dt) {
  StepReport report;
  report.dt = dt;
  const State start = m_state;
  const double areaBefore = meshArea(m_state.particles, m_state.mesh);
  const bool remap = m_scene.nodalMassRemap && m_state.particles.hasMass();
  Particles before;
  FluidMesh meshBefore;
  if (remap) {
    // The masses follow the re-triangulation: hold the excess e_a = A_a - m_a / rho in the mass array through the
    // remeshing (split and merged like a mass), add each node's share of the net area its patch of changed faces
    // made, and set m_a = rho (A_a - e_a) on the new mesh.
    before = m_state.particles;
    meshBefore = m_state.mesh;
    Particles& p = m_state.particles;
    const std::vector<double> area = nodalFluidAreas(p, m_state.mesh);
    for (std::size_t a = 0; a < p.size(); ++a)
      if (!p.isWall(a)) p.mass[a] = area[a] - p.mass[a] / m_bodies[static_cast<std::size_t>(p.bodyId[a])].density;
  }
  report.remeshStats = remesh(m_state.particles, m_state.mesh, m_scene.remesh, dt);
  const double areaRemeshed = meshArea(m_state.particles, m_state.mesh);
  if (remap) {
    Particles& p = m_state.particles;
    std::vector<double> created;
    nodalAreaCreation(before, meshBefore, p, m_state.mesh, created);
    const std::vector<double> area = nodalFluidAreas(p, m_state.mesh);
    for (std::size_t a = 0; a < p.size(); ++a)
      if (!p.isWall(a))
        p.mass[a] = m_bodies[static_cast<std::size_t>(p.bodyId[a])].density * (area[a] - p.mass[a] - created[a]);
  }
  if (m_scene.nodalMassCorrection > 0)
    m_solver.setNodalAreaRates(nodalAreaRates(m_state.particles, m_state.mesh, m_bodies, m_scene.nodalMassCorrection, dt));
  const PspgStepResult result = m_solver.step(m_state.particles, m_state.mesh, m_bodies, m_scene.solver, dt);
  report.status = result.status;
  report.message = result.message;
  report.iterations = result.iterations;
  report.solverTimings = result.timings;
  if (result.status != SolveStatus::Converged) {
    m_state = start;
    return report;
  }
  report.areaChangeRemesh = areaRemeshed - areaBefore;
  report.areaChangeSolver = meshArea(m_state.particles, m_state.mesh) - areaRemeshed;
  m_state.time += dt;
  m_state.wallReactions = result.wallReactions;
  // Nodes the remeshing removed at a wall hand it their momentum over this step (Remesher: WallAbsorption).
  for (const WallAbsorption& w : report.remeshStats.absorbed) {
    if (w.wallParticle < 0 || w.body < 0 || static_cast<std::size_t>(w.wallParticle) >= m_state.wallReactions.size())
      continue;
    const Vec2 force = m_bodies[static_cast<std::size_t>(w.body)].density * w.areaVelocity / dt;
    m_state.wallReactions[static_cast<std::size_t>(w.wallParticle)] += force;
    report.absorbedImpulse += dt * force;
  }
  report.viscousDissipation = result.viscousDissipation;
  // Work by the fluid on the walls: the nodal reactions F_{n+1} times the wall particles' displacement over the
  // step (the velocity prescribed over the step times dt; zero for fixed walls).
  const Particles& p = m_state.particles;
  for (std::size_t a = 0; a < p.size(); ++a) {
    if (!p.isWall(a)) continue;
    const double work = dt * m_state.wallReactions[a].dot(p.vStep[a]);
    report.wallWork += work;
    if (m_scene.interfaceWalls[p.wallId[a]]) report.interfaceWork += work;
  }
  return report;
}

double FluidSimulation::cflStep() const {
  if (m_scene.time.cfl <= 0) return std::numeric_limits<double>::infinity();
  double speed = 0, h = std::numeric_limits<double>::infinity();
  const Particles& p = m_state.particles;
  for (std::size_t a = 0; a < p.size(); ++a) {
    speed = std::max(speed, p.v[a].norm());
    h = std::min(h, p.h[a]);
  }
  return speed > 0 ? m_scene.time.cfl * h / speed : std::numeric_limits<double>::infinity();
}

Vec2 FluidSimulation::wallForce(int wall) const {
  Vec2 force = Vec2::Zero();
  const Particles& p = m_state.particles;
  for (std::size_t a = 0; a < p.size(); ++a)
    if (p.isWall(a) && p.wallId[a] == wall) force += m_state.wallReactions[a];
  return force;
}

double FluidSimulation::probePressure(std::size_t i) const {
  const int particle = m_probeParticle[i];
  const double ambient = m_scene.solver.surfacePressure;
  if (particle >= 0) return m_state.mesh.inMesh[particle] ? m_state.particles.p[particle] : ambient;
  const double p = interpolatePressure(m_state.particles, m_state.mesh, m_scene.probes[i].point);
  return std::isnan(p) ? ambient : p;
}

}  // namespace pfsi::fluid
