#include "fluid_pfem/Remesher.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

namespace pfsi::fluid {

namespace {

double g_diagInsideRejected = 0, g_diagInsideAlpha = 0, g_diagInsideWall = 0;

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<unsigned, Kernel>;
using FaceBase = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
// boundaryConstraints: the same vertices and face info on a constrained Delaunay triangulation whose constraints
// may touch but not properly cross (crossing pairs are filtered out before insertion).
using ConstrainedFaceBase =
    CGAL::Triangulation_face_base_with_info_2<int, Kernel, CGAL::Constrained_triangulation_face_base_2<Kernel>>;
using ConstrainedTds = CGAL::Triangulation_data_structure_2<VertexBase, ConstrainedFaceBase>;
using ConstrainedDelaunay = CGAL::Constrained_Delaunay_triangulation_2<
    Kernel, ConstrainedTds, CGAL::No_constraint_intersection_requiring_constructions_tag>;

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool isFinite(const Vec2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

/// Distance from p to the segment [a, b].
double pointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

/// Uniform bucket grid over the finite particle positions (counting sort, O(N)), for close-pair queries.
class PointGrid {
 public:
  /// Bucket `x` into square cells of at least `cellSize` (enlarged so that there are at most ~4 N cells).
  void build(const std::vector<Vec2>& x, double cellSize) {
    Vec2 lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
    Vec2 hi = -lo;
    std::size_t finite = 0;
    for (const Vec2& p : x)
      if (isFinite(p)) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        ++finite;
      }
    m_items.clear();
    m_start.assign(1, 0);
    m_nx = m_ny = 0;
    if (finite == 0) return;
    const Vec2 extent = hi - lo;
    const double maxCells = 4.0 * static_cast<double>(finite) + 16.0;
    m_cell = std::max({cellSize, std::sqrt(extent.x() * extent.y() / maxCells), extent.maxCoeff() / maxCells, 1e-300});
    m_origin = lo;
    m_nx = static_cast<int>(extent.x() / m_cell) + 1;
    m_ny = static_cast<int>(extent.y() / m_cell) + 1;
    m_start.assign(static_cast<std::size_t>(m_nx) * m_ny + 1, 0);
    m_cellOf.resize(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      m_cellOf[i] = isFinite(x[i]) ? cellIndex(x[i]) : -1;
      if (m_cellOf[i] >= 0) ++m_start[m_cellOf[i] + 1];
    }
    for (std::size_t c = 1; c < m_start.size(); ++c) m_start[c] += m_start[c - 1];
    m_items.resize(finite);
    m_fill.assign(m_start.begin(), m_start.end() - 1);
    for (std::size_t i = 0; i < x.size(); ++i)
      if (m_cellOf[i] >= 0) m_items[m_fill[m_cellOf[i]]++] = static_cast<int>(i);
  }

  /// Call f(j) for every particle j bucketed in a cell overlapping the box [lo, hi].
  template <class F>
  void visitBox(const Vec2& lo, const Vec2& hi, F&& f) const {
    if (m_nx == 0) return;
    const int i0 = clampX(lo.x()), i1 = clampX(hi.x()), j0 = clampY(lo.y()), j1 = clampY(hi.y());
    for (int cj = j0; cj <= j1; ++cj)
      for (int ci = i0; ci <= i1; ++ci) {
        const int c = cj * m_nx + ci;
        for (int k = m_start[c]; k < m_start[c + 1]; ++k) f(m_items[k]);
      }
  }

 private:
  int clampX(double v) const { return std::clamp(static_cast<int>(std::floor((v - m_origin.x()) / m_cell)), 0, m_nx - 1); }
  int clampY(double v) const { return std::clamp(static_cast<int>(std::floor((v - m_origin.y()) / m_cell)), 0, m_ny - 1); }
  int cellIndex(const Vec2& p) const { return clampY(p.y()) * m_nx + clampX(p.x()); }

  double m_cell = 1;
  Vec2 m_origin{0, 0};
  int m_nx = 0, m_ny = 0;
  std::vector<int> m_start, m_fill, m_items, m_cellOf;
};

/// The previous step's fluid domain at the particles' current positions: its triangles as coordinates (valid
/// across node addition/removal), bucketed by bounding box on a uniform grid, for "is this point fluid?" queries.
class PreviousDomain {
 public:
  void clear() {
    m_triangles.clear();
    m_nx = m_ny = 0;
  }
  bool empty() const { return m_triangles.empty(); }

  void build(const Particles& particles, const FluidMesh& mesh, double cellSize) {
    clear();
    for (const auto& t : mesh.triangles) m_triangles.push_back({particles.x[t[0]], particles.x[t[1]], particles.x[t[2]]});
    if (m_triangles.empty()) return;
    Vec2 lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
    Vec2 hi = -lo;
    for (const auto& t : m_triangles)
      for (const Vec2& p : t) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    const Vec2 extent = hi - lo;
    const double maxCells = 4.0 * static_cast<double>(m_triangles.size()) + 16.0;
    m_cell = std::max({cellSize, std::sqrt(extent.x() * extent.y() / maxCells), extent.maxCoeff() / maxCells, 1e-300});
    m_origin = lo;
    m_nx = static_cast<int>(extent.x() / m_cell) + 1;
    m_ny = static_cast<int>(extent.y() / m_cell) + 1;
    m_start.assign(static_cast<std::size_t>(m_nx) * m_ny + 1, 0);
    const auto forCells = [&](const std::array<Vec2, 3>& t, auto&& f) {
      const Vec2 a = t[0].cwiseMin(t[1]).cwiseMin(t[2]), b = t[0].cwiseMax(t[1]).cwiseMax(t[2]);
      for (int cj = clampY(a.y()); cj <= clampY(b.y()); ++cj)
        for (int ci = clampX(a.x()); ci <= clampX(b.x()); ++ci) f(cj * m_nx + ci);
    };
    for (const auto& t : m_triangles) forCells(t, [&](int c) { ++m_start[c + 1]; });
    for (std::size_t c = 1; c < m_start.size(); ++c) m_start[c] += m_start[c - 1];
    m_items.resize(m_start.back());
    m_fill.assign(m_start.begin(), m_start.end() - 1);
    for (std::size_t k = 0; k < m_triangles.size(); ++k)
      forCells(m_triangles[k], [&](int c) { m_items[m_fill[c]++] = static_cast<int>(k); });
  }

  /// True when `x` lies in one of the previous triangles (closed, with a relative tolerance of 1e-9).
  bool contains(const Vec2& x) const {
    if (m_nx == 0) return false;
    const double fx = (x.x() - m_origin.x()) / m_cell, fy = (x.y() - m_origin.y()) / m_cell;
    if (fx < -1 || fy < -1 || fx > m_nx + 1 || fy > m_ny + 1) return false;
    const int c = clampY(x.y()) * m_nx + clampX(x.x());
    for (int k = m_start[c]; k < m_start[c + 1]; ++k) {
      const auto& t = m_triangles[m_items[k]];
      const double area = signedArea(t[0], t[1], t[2]);
      const double tol = -1e-9 * std::abs(area);
      if (signedArea(x, t[1], t[2]) * (area > 0 ? 1 : -1) >= tol && signedArea(t[0], x, t[2]) * (area > 0 ? 1 : -1) >= tol &&
          signedArea(t[0], t[1], x) * (area > 0 ? 1 : -1) >= tol)
        return true;
    }
    return false;
  }

 private:
  int clampX(double v) const { return std::clamp(static_cast<int>(std::floor((v - m_origin.x()) / m_cell)), 0, m_nx - 1); }
  int clampY(double v) const { return std::clamp(static_cast<int>(std::floor((v - m_origin.y()) / m_cell)), 0, m_ny - 1); }

  std::vector<std::array<Vec2, 3>> m_triangles;
  double m_cell = 1;
  Vec2 m_origin{0, 0};
  int m_nx = 0, m_ny = 0;
  std::vector<int> m_start, m_fill, m_items;
};

/// Buffers reused from one remesh to the next (no per-step allocation once warmed up).
struct Workspace {
  Delaunay triangulation;
  ConstrainedDelaunay constrained;
  std::vector<std::array<int, 2>> constraints;        ///< boundaryConstraints: the previous boundary, this step's indices
  std::vector<std::pair<int, double>> created;        ///< recordCreatedArea: (fluid node, area) of this remesh
  std::vector<std::array<int, 3>> splitEdges;         ///< surface edges split this step: (a, b, midpoint)
  std::vector<ConstrainedDelaunay::Vertex_handle> handles;  ///< per particle: its vertex in `constrained`
  std::vector<std::pair<Point, unsigned>> points;
  std::vector<bool> remove;
  std::vector<bool> surface;  ///< per particle: exposed in the previous mesh (see exposed())
  std::vector<std::array<std::int64_t, 3>> surfaceTriangles;  ///< sorted tag triples of previous all-exposed triangles
  std::vector<double> nodeArea;     ///< per particle: a third of the area of its triangles (node addition)
  std::vector<Vec2> addedPoints;    ///< positions of the nodes added this step
  PointGrid grid;
  PreviousDomain previousDomain;
  std::vector<Vec2> gradient;       ///< area gradient at the boundary nodes (conserveArea)
};

/// Sorted tags of a triangle, the key of the previous-step lookup.
std::array<std::int64_t, 3> tagKey(const Particles& particles, int a, int b, int c) {
  std::array<std::int64_t, 3> key = {particles.tag[a], particles.tag[b], particles.tag[c]};
  std::sort(key.begin(), key.end());
  return key;
}

/// A node is exposed in `mesh` when it faces the air: on the free surface (a fluid node, or a wall node on a
/// non-wall-wall boundary edge) or in no triangle (a flying fluid node, a dry wall node).
bool exposed(const FluidMesh& mesh, std::size_t i) { return mesh.freeSurface[i] || !mesh.inMesh[i]; }

/// Triangles of `mesh` whose three vertices are exposed, as sorted tag triples.
void collectSurfaceTriangles(const Particles& particles, const FluidMesh& mesh,
                             std::vector<std::array<std::int64_t, 3>>& out) {
  out.clear();
  for (const auto& t : mesh.triangles)
    if (exposed(mesh, t[0]) && exposed(mesh, t[1]) && exposed(mesh, t[2]))
      out.push_back(tagKey(particles, t[0], t[1], t[2]));
  std::sort(out.begin(), out.end());
}

thread_local Workspace t_workspace;

bool meshMatches(const Particles& particles, const FluidMesh& mesh) {
  return mesh.inMesh.size() == particles.size() && mesh.freeSurface.size() == particles.size();
}

/// Smallest distance from `x` to a particle (grid of the particles before addition) or to one of the points in
/// `added`, capped at `limit` (returns `limit` when nothing is closer).
double nearestDistance(const Particles& particles, const PointGrid& grid, const std::vector<Vec2>& added,
                       const Vec2& x, double limit) {
  double best = limit;
  const Vec2 pad(limit, limit);
  grid.visitBox(x - pad, x + pad, [&](int j) { best = std::min(best, (particles.x[j] - x).norm()); });
  for (const Vec2& y : added) best = std::min(best, (y - x).norm());
  return best;
}

/// Node addition on the previous mesh (at the particles' current positions), capped by the particle density:
/// (1) interior: a triangle with no free-surface vertex, area > omega h_e^2, whose fluid vertices have a mean nodal
/// area (a third of the area of the triangles around the node) > zeta h_e^2 — the local density is below
/// 1 / (zeta h^2) — gets a node at its circumcentre when that lies inside it (the centre of the largest empty circle),
/// else at the midpoint of its longest edge that is not wall-wall; v and p interpolated linearly there (barycentric
/// weights; the edge's ends for a midpoint). Candidates are taken largest nodal area first, and a node is added only
/// when it is at least delta h_e from every node (existing or added this step). A stretched
/// but not diluted region (shear: nodal areas ~ h^2) gets no node, so the node count cannot run away.
/// (2) surface: a node at the midpoint of every fluid-fluid boundary edge longer than lambda (h_a + h_b) / 2, v, p,
/// h averaged over its ends (no distance test: a surface split that is refused loses area when the alpha test then
/// drops the stretched triangle; the surface node spacing stays >= lambda h / 2). It splits a kept triangle into two with the
/// same total area, so a stretched free surface is refined before the alpha test would drop its triangles (area
/// loss). Fluid-wall boundary edges are not split: at a moving contact line that would put fluid in the air
/// between the front and the wall ahead of it.
/// Returns the numbers of nodes added by (1) and by (2); the nodes of (2) are appended last.
std::pair<int, int> addNodes(Particles& particles, const FluidMesh& mesh, const RemeshSettings& settings,
                             Workspace& ws) {
  std::int64_t nextTag = 0;
  for (std::int64_t t : particles.tag) nextTag = std::max(nextTag, t + 1);
  const std::size_t n = particles.size();
  double hMax = 0;
  for (double hi : particles.h) hMax = std::max(hMax, hi);
  ws.grid.build(particles.x, std::max(settings.addDistanceFactor, 1e-3) * hMax);
  ws.nodeArea.assign(n, 0.0);
  for (const auto& t : mesh.triangles) {
    const double third = std::abs(signedArea(particles.x[t[0]], particles.x[t[1]], particles.x[t[2]])) / 3.0;
    for (int k : t) ws.nodeArea[k] += third;
  }
  struct Candidate {
    double dilution;  ///< mean nodal area of the fluid vertices / h_e^2
    int triangle;
  };
  std::vector<Candidate> candidates;
  for (std::size_t e = 0; e < mesh.triangles.size(); ++e) {
    const auto& tri = mesh.triangles[e];
    const int a = tri[0], b = tri[1], c = tri[2];
    if (mesh.freeSurface[a] || mesh.freeSurface[b] || mesh.freeSurface[c]) continue;
    const double he = (particles.h[a] + particles.h[b] + particles.h[c]) / 3.0;
    if (std::abs(signedArea(particles.x[a], particles.x[b], particles.x[c])) <= settings.addAreaFactor * he * he)
      continue;
    double fluidArea = 0;
    int fluid = 0;
    for (int k : tri)
      if (!particles.isWall(k)) {
        fluidArea += ws.nodeArea[k];
        ++fluid;
      }
    if (fluid == 0) continue;
    const double dilution = fluidArea / fluid / (he * he);
    if (dilution > settings.addDensityFactor) candidates.push_back({dilution, static_cast<int>(e)});
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& l, const Candidate& r) {
    return l.dilution != r.dilution ? l.dilution > r.dilution : l.triangle < r.triangle;
  });
  std::vector<Vec2>& addedAt = ws.addedPoints;
  addedAt.clear();
  int added = 0;
  for (const Candidate& cand : candidates) {
    const auto& tri = mesh.triangles[cand.triangle];
    const int a = tri[0], b = tri[1], c = tri[2];
    const Vec2 &xa = particles.x[a], &xb = particles.x[b], &xc = particles.x[c];
    const double area2 = 2.0 * signedArea(xa, xb, xc);
    if (!(std::abs(area2) > 0)) continue;
    // Circumcentre and its barycentric weights (w_k = sin 2 theta_k / sum: all >= 0 for a non-obtuse triangle).
    const double la = (xb - xc).squaredNorm(), lb = (xc - xa).squaredNorm(), lc = (xa - xb).squaredNorm();
    std::array<double, 3> w = {la * (lb + lc - la), lb * (lc + la - lb), lc * (la + lb - lc)};
    const double wSum = w[0] + w[1] + w[2];
    if (w[0] >= 0 && w[1] >= 0 && w[2] >= 0 && wSum > 0) {
      for (double& wk : w) wk /= wSum;
    } else {
      // Longest edge not wall-wall: its midpoint.
      const std::array<std::array<int, 3>, 3> edges = {{{b, c, 0}, {c, a, 1}, {a, b, 2}}};
      const std::array<double, 3> len2 = {la, lb, lc};
      int best = -1;
      for (int k = 0; k < 3; ++k) {
        if (particles.isWall(edges[k][0]) && particles.isWall(edges[k][1])) continue;
        if (best < 0 || len2[k] > len2[best]) best = k;
      }
      if (best < 0) continue;
      w = {0.5, 0.5, 0.5};
      w[best] = 0;  // the vertex opposite the edge
    }
    const Vec2 x = w[0] * xa + w[1] * xb + w[2] * xc;
    const double he = (particles.h[a] + particles.h[b] + particles.h[c]) / 3.0;
    const double minDistance = settings.addDistanceFactor * he;
    if (nearestDistance(particles, ws.grid, addedAt, x, minDistance) < minDistance) continue;
    int fluidVertex = -1;
    for (int k : tri)
      if (!particles.isWall(k)) fluidVertex = k;
    particles.add(x, w[0] * particles.v[a] + w[1] * particles.v[b] + w[2] * particles.v[c],
                  w[0] * particles.p[a] + w[1] * particles.p[b] + w[2] * particles.p[c], NodeKind::Fluid, -1,
                  particles.bodyId[fluidVertex], he, nextTag++);
    addedAt.push_back(x);
    ++added;
  }
  int onSurface = 0;
  for (const auto& edge : mesh.boundaryEdges) {
    const int a = edge[0], b = edge[1];
    if (particles.isWall(a) || particles.isWall(b)) continue;
    const double he = 0.5 * (particles.h[a] + particles.h[b]);
    if ((particles.x[b] - particles.x[a]).norm() <= settings.addEdgeFactor * he) continue;
    const Vec2 x = 0.5 * (particles.x[a] + particles.x[b]);
    particles.add(x, 0.5 * (particles.v[a] + particles.v[b]), 0.5 * (particles.p[a] + particles.p[b]),
                  NodeKind::Fluid, -1, particles.bodyId[a], he, nextTag++);
    ws.splitEdges.push_back({a, b, static_cast<int>(particles.size()) - 1});
    ++onSurface;
  }
  return {added, onSurface};
}

/// Flag fluid particles outside the domain box or with non-finite positions; returns their number.
int flagOutside(const Particles& particles, const RemeshSettings& settings, std::vector<bool>& remove) {
  int dropped = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (particles.isWall(i)) continue;
    const Vec2& p = particles.x[i];
    const bool inside = isFinite(p) && (p.array() >= settings.domainMin.array()).all() &&
                        (p.array() <= settings.domainMax.array()).all();
    if (!inside) {
      remove[i] = true;
      ++dropped;
    }
  }
  return dropped;
}

/// Node removal: of two fluid nodes closer than gamma * (h_i + h_j) / 2 (gamma halved when one of them is exposed:
/// on the free surface or flying) remove one, the interior one first; remove fluid nodes closer than gamma_w * h_i
/// to a wall particle or a wall segment. A node removed at a wall is absorbed by it: its momentum relative to the
/// wall, (nodal area on the previous mesh) x (v - v_wall), is handed to the wall particle (split between a
/// segment's two ends by the position of the closest point) in `absorbed`, so that it reaches the wall as an impulse
/// instead of vanishing (a node that was in no triangle has no nodal area and carries nothing). Returns the number
/// removed.
int flagTooClose(const Particles& particles, const std::vector<bool>& surface, const RemeshSettings& settings,
                 PointGrid& grid, std::vector<bool>& remove, const std::vector<double>& nodeArea,
                 std::vector<WallAbsorption>& absorbed) {
  const std::size_t n = particles.size();
  double hMax = 0;
  for (double hi : particles.h) hMax = std::max(hMax, hi);
  const double gamma = settings.removeDistanceFactor, gammaWall = settings.wallDistanceFactor;
  const double reach = std::max(gamma, gammaWall) * hMax;
  if (!(reach > 0)) return 0;
  grid.build(particles.x, reach);
  int removed = 0;
  const auto absorb = [&](std::size_t node, std::size_t wall, double share) {
    const double area = node < nodeArea.size() ? nodeArea[node] : 0.0;
    if (area > 0 && share > 0)
      absorbed.push_back({static_cast<int>(wall), particles.bodyId[node],
                          share * area * (particles.v[node] - particles.vStep[wall])});
  };
  const Vec2 pad(reach, reach);
  for (std::size_t i = 0; i < n; ++i) {
    if (particles.isWall(i) || remove[i]) continue;
    const Vec2& xi = particles.x[i];
    grid.visitBox(xi - pad, xi + pad, [&](int j) {
      const auto uj = static_cast<std::size_t>(j);
      if (remove[i] || uj == i || remove[uj]) return;
      const double d = (particles.x[uj] - xi).norm();
      if (particles.isWall(uj)) {
        if (d < gammaWall * particles.h[i]) {
          remove[i] = true;
          ++removed;
          absorb(i, uj, 1.0);
        }
        return;
      }
      const double factor = (surface[i] || surface[uj]) ? 0.5 * gamma : gamma;
      if (d >= factor * 0.5 * (particles.h[i] + particles.h[uj])) return;
      std::size_t victim = std::max(i, uj);
      if (surface[i] != surface[uj]) victim = surface[i] ? uj : i;
      remove[victim] = true;
      ++removed;
    });
  }
  for (std::size_t j = 0; j + 1 < n; ++j) {
    if (!particles.isWall(j) || !particles.isWall(j + 1) || particles.wallId[j] != particles.wallId[j + 1]) continue;
    const Vec2 &a = particles.x[j], &b = particles.x[j + 1];
    if (!isFinite(a) || !isFinite(b) || (b - a).norm() > 2.0 * std::max(particles.h[j], particles.h[j + 1])) continue;
    const Vec2 wallPad(gammaWall * hMax, gammaWall * hMax);
    grid.visitBox(a.cwiseMin(b) - wallPad, a.cwiseMax(b) + wallPad, [&](int k) {
      const auto uk = static_cast<std::size_t>(k);
      if (particles.isWall(uk) || remove[uk]) return;
      if (pointSegmentDistance(particles.x[uk], a, b) < gammaWall * particles.h[uk]) {
        remove[uk] = true;
        ++removed;
        const Vec2 ab = b - a;
        const double s = std::clamp((particles.x[uk] - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
        absorb(uk, j, 1.0 - s);
        absorb(uk, j + 1, s);
      }
    });
  }
  return removed;
}

/// Altitude of the triangle (a, b, c) over its longest edge: the width of the air it spans (0 when degenerate).
double altitudeOverLongestEdge(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  return longest > 0 ? 2.0 * std::abs(signedArea(a, b, c)) / longest : 0.0;
}

/// Gap of a candidate contact face (RemeshSettings::contactDistanceFactor): its altitude over its longest edge,
/// now or at the positions x + lookahead v the nodes reach over the coming step, whichever is smaller (0 when
/// the face would invert: the nodes cross). An opening face has no credit.
double contactGap(const Particles& particles, int a, int b, int c, double lookahead) {
  const Vec2 &xa = particles.x[a], &xb = particles.x[b], &xc = particles.x[c];
  const double now = altitudeOverLongestEdge(xa, xb, xc);
  if (!(lookahead > 0)) return now;
  const Vec2 ya = xa + lookahead * particles.v[a], yb = xb + lookahead * particles.v[b],
             yc = xc + lookahead * particles.v[c];
  if (signedArea(xa, xb, xc) * signedArea(ya, yb, yc) <= 0) return 0.0;
  return std::min(now, altitudeOverLongestEdge(ya, yb, yc));
}

/// Alpha shape on the triangulation: keep finite faces with circumradius <= alpha * h_e that are not
/// wall-wall-wall. A face joining three nodes that were all exposed in the previous mesh (on the free surface or
/// in no triangle: surface and flying fluid nodes, surface and dry wall nodes), and that was not a triangle of the previous mesh, is a new connection
/// across the air: it is kept only under the stricter contactAlpha (a chord triangle of a convex surface has circumradius = the surface's radius of
/// curvature, and a bridge across a gap g between aligned surface nodes has (h^2/4 + g^2) / (2g)), so that
/// surfaces merge only when they come within ~h instead of the gain of area that alpha bridging gives every
/// step (free surface against free surface, or against a wall). Also keep an alpha-rejected face whose three neighbours are all kept (a one-element void
/// inside the fluid: below the mesh resolution, and once flagged free surface it would never be refilled by node
/// addition, so it would be a permanent loss of area). Then boundary edges (kept face next to an infinite or
/// dropped one), free-surface and in-mesh flags. Returns the number of voids filled.
template <class Triangulation>
int extractMesh(const Particles& particles, Triangulation& dt, const RemeshSettings& settings,
                const std::vector<bool>& previousSurface,
                const std::vector<std::array<std::int64_t, 3>>& previousSurfaceTriangles,
                const PreviousDomain& previousDomain, FluidMesh& mesh, RemeshStats& stats, double stepDt,
                std::vector<std::pair<int, double>>* created) {
  enum : int { WallOnly = -1, Rejected = 0, Kept = 1, Filled = 2 };
  const auto credit = [&](int a, int b, int c, double area) {
    if (!created) return;
    const int fluid = int(!particles.isWall(a)) + int(!particles.isWall(b)) + int(!particles.isWall(c));
    for (int k : {a, b, c})
      if (!particles.isWall(k)) created->push_back({k, area / fluid});
  };
  const std::size_t n = particles.size();
  mesh.clear();
  mesh.freeSurface.assign(n, false);
  mesh.inMesh.assign(n, false);
  const auto node = [](typename Triangulation::Face_handle f, int k) {
    return static_cast<int>(f->vertex(k)->info());
  };
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    const int a = node(f, 0), b = node(f, 1), c = node(f, 2);
    if (particles.isWall(a) && particles.isWall(b) && particles.isWall(c)) {
      f->info() = WallOnly;
      continue;
    }
    const double he = (particles.h[a] + particles.h[b] + particles.h[c]) / 3.0;
    const double radius = circumradius(particles.x[a], particles.x[b], particles.x[c]);
    double limit = settings.alpha;
    const auto longestEdge = [&]() {
      return std::max({(particles.x[a] - particles.x[b]).norm(), (particles.x[b] - particles.x[c]).norm(),
                       (particles.x[c] - particles.x[a]).norm()});
    };
    if (settings.boundaryConstraints && settings.insideAlpha > settings.alpha && radius > settings.alpha * he &&
        longestEdge() <= std::sqrt(3.0) * settings.insideAlpha * he &&
        std::abs(signedArea(particles.x[a], particles.x[b], particles.x[c])) >=
            ((particles.isWall(a) || particles.isWall(b) || particles.isWall(c)) ? 1e-6 : 0.01) * he * he &&
        !previousDomain.empty() && previousDomain.contains((particles.x[a] + particles.x[b] + particles.x[c]) / 3.0)) {
      // Constrained: a face of the previous domain keeps its area up to the looser insideAlpha (separation).
      f->info() = Kept;
      continue;
    }
    if (radius <= settings.alpha * he && !previousSurface.empty() &&
        (previousSurface[a] || previousSurface[b] || previousSurface[c])) {
      const bool allExposed = previousSurface[a] && previousSurface[b] && previousSurface[c];
      if (!previousDomain.empty()) {
        // Domain memory: a face next to the previous surface is fluid if its centroid was fluid; outside the
        // previous domain only a contact (three previously exposed nodes) under contactAlpha, or by gap when
        // contactDistanceFactor > 0.
        const Vec2 centroid = (particles.x[a] + particles.x[b] + particles.x[c]) / 3.0;
        if (!previousDomain.contains(centroid)) {
          if (!allExposed)
            limit = 0.0;
          else if (settings.contactDistanceFactor > 0)
            limit = contactGap(particles, a, b, c, settings.contactClosingFactor * stepDt) <=
                            settings.contactDistanceFactor * he
                        ? settings.alpha
                        : 0.0;
          else
            limit = settings.contactAlpha;
          if (radius <= limit * he) {
            const double area = std::abs(signedArea(particles.x[a], particles.x[b], particles.x[c]));
            credit(a, b, c, area);
            stats.contactArea += area;
            if (particles.isWall(a) || particles.isWall(b) || particles.isWall(c)) stats.contactAreaWall += area;
          }
        }
      } else if (allExposed && settings.contactDistanceFactor > 0 &&
                 !std::binary_search(previousSurfaceTriangles.begin(), previousSurfaceTriangles.end(),
                                     tagKey(particles, a, b, c))) {
        limit = contactGap(particles, a, b, c, settings.contactClosingFactor * stepDt) <=
                        settings.contactDistanceFactor * he
                    ? settings.alpha
                    : 0.0;
      } else if (allExposed && radius > settings.contactAlpha * he &&
                 !std::binary_search(previousSurfaceTriangles.begin(), previousSurfaceTriangles.end(),
                                     tagKey(particles, a, b, c))) {
        limit = settings.contactAlpha;
      }
    }
    f->info() = radius <= limit * he ? Kept : Rejected;
  }
  int filled = 0;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    if (f->info() != Rejected) continue;
    bool enclosed = true;
    for (int k = 0; k < 3 && enclosed; ++k) {
      const auto nb = f->neighbor(k);
      enclosed = !dt.is_infinite(nb) && nb->info() == Kept;
    }
    if (enclosed) {
      f->info() = Filled;
      ++filled;
      const double area = std::abs(signedArea(particles.x[node(f, 0)], particles.x[node(f, 1)], particles.x[node(f, 2)]));
      stats.filledArea += area;
      credit(node(f, 0), node(f, 1), node(f, 2), area);
    }
  }
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    if (f->info() < Kept) {
      if (f->info() == Rejected && !previousDomain.empty()) {
        const int a = node(f, 0), b = node(f, 1), c = node(f, 2);
        if (previousDomain.contains((particles.x[a] + particles.x[b] + particles.x[c]) / 3.0)) {
          const double ar = std::abs(signedArea(particles.x[a], particles.x[b], particles.x[c]));
          credit(a, b, c, -ar);  // a face of the previous domain lost: area to give back
          g_diagInsideRejected += ar;
          const double he = (particles.h[a] + particles.h[b] + particles.h[c]) / 3.0;
          const double radius = circumradius(particles.x[a], particles.x[b], particles.x[c]);
          if (radius > settings.alpha * he) g_diagInsideAlpha += ar;
          if (particles.isWall(a) || particles.isWall(b) || particles.isWall(c)) {
            g_diagInsideWall += ar;
            if (std::getenv("PFSI_BCFACES"))
              std::fprintf(stderr, "FACE walls %d longest %.3f area %.4f radius %.3f area_he2 %.4f\n",
                           int(particles.isWall(a)) + int(particles.isWall(b)) + int(particles.isWall(c)),
                           std::max({(particles.x[a] - particles.x[b]).norm(), (particles.x[b] - particles.x[c]).norm(),
                                     (particles.x[c] - particles.x[a]).norm()}) / he, ar / (he * he), radius / he, ar / (he * he));
          }
        }
      }
      f->info() = -1;
      continue;
    }
    const int a = node(f, 0), b = node(f, 1), c = node(f, 2);
    f->info() = static_cast<int>(mesh.triangles.size());
    mesh.triangles.push_back({a, b, c});
    mesh.inMesh[a] = mesh.inMesh[b] = mesh.inMesh[c] = true;
  }
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    if (f->info() < 0) continue;
    for (int k = 0; k < 3; ++k) {
      const auto nb = f->neighbor(k);
      if (!dt.is_infinite(nb) && nb->info() >= 0) continue;
      const int a = node(f, Triangulation::ccw(k)), b = node(f, Triangulation::cw(k));
      mesh.boundaryEdges.push_back({a, b});
      if (!(particles.isWall(a) && particles.isWall(b))) mesh.freeSurface[a] = mesh.freeSurface[b] = true;
    }
  }
  return filled;
}

/// Conservative redistribution of the area the remeshing made (RemeshSettings::conserveArea): move the fluid
/// nodes of the boundary along the area gradient g_i = dA/dx_i (half the sum of the outward normals times the
/// lengths of their boundary edges: exact for the sum of the kept triangles) by s g_i, s = -(A - A_target) / sum
/// |g_i|^2 — the smallest displacement (least squares) that restores A_target to first order; two passes make it
/// exact to round-off. A node moves at most maxMove * h_i per step (what is left is carried by nothing: the
/// remaining change is reported by the area). Wall nodes never move. Returns the area change applied (m^2).
double redistributeArea(Particles& particles, const FluidMesh& mesh, double target, double maxMove,
                        std::vector<Vec2>& gradient) {
  double applied = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const double area = meshArea(particles, mesh);
    const double excess = area - target;
    if (!(std::abs(excess) > 1e-14 * std::abs(target))) break;
    gradient.assign(particles.size(), Vec2::Zero());
    for (const auto& e : mesh.boundaryEdges) {
      const int a = e[0], b = e[1];
      if (particles.isWall(a) && particles.isWall(b)) continue;
      const Vec2 d = particles.x[b] - particles.x[a];
      const Vec2 half(0.5 * d.y(), -0.5 * d.x());  // outward (the kept face is on the left of a -> b)
      if (!particles.isWall(a)) gradient[a] += half;
      if (!particles.isWall(b)) gradient[b] += half;
    }
    double norm2 = 0;
    for (std::size_t i = 0; i < particles.size(); ++i) norm2 += gradient[i].squaredNorm();
    if (!(norm2 > 0)) break;
    double step = -excess / norm2;
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const double g = gradient[i].norm();
      if (g > 0 && std::abs(step) * g > maxMove * particles.h[i]) step = std::copysign(maxMove * particles.h[i] / g, step);
    }
    for (std::size_t i = 0; i < particles.size(); ++i)
      if (!particles.isWall(i)) particles.x[i] += step * gradient[i];
    applied += meshArea(particles, mesh) - area;
  }
  return applied;
}

/// boundaryConstraints: drop both edges of every pair that properly crosses (the surfaces moved through each other
/// within the step; CGAL would need a new vertex there). Touching, collinear overlaps and an end on another edge
/// need no construction and are kept. Edges bucketed by midpoint on a grid of cell = the longest edge, so crossing
/// edges are in neighbouring cells. Returns the number dropped.
int dropCrossingConstraints(const Particles& particles, std::vector<std::array<int, 2>>& edges) {
  if (edges.size() < 2) return 0;
  const auto point = [&](int i) { return Point(particles.x[i].x(), particles.x[i].y()); };
  double cell = 0;
  Vec2 lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max()), hi = -lo;
  for (const auto& e : edges) {
    cell = std::max(cell, (particles.x[e[1]] - particles.x[e[0]]).norm());
    for (int k : e) {
      lo = lo.cwiseMin(particles.x[k]);
      hi = hi.cwiseMax(particles.x[k]);
    }
  }
  cell = std::max({cell, (hi - lo).maxCoeff() / 4096.0, 1e-300});
  const int nx = static_cast<int>((hi.x() - lo.x()) / cell) + 1, ny = static_cast<int>((hi.y() - lo.y()) / cell) + 1;
  std::vector<int> start(static_cast<std::size_t>(nx) * ny + 1, 0), items(edges.size()), home(edges.size());
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const Vec2 mid = 0.5 * (particles.x[edges[k][0]] + particles.x[edges[k][1]]);
    const int ci = std::clamp(static_cast<int>((mid.x() - lo.x()) / cell), 0, nx - 1);
    const int cj = std::clamp(static_cast<int>((mid.y() - lo.y()) / cell), 0, ny - 1);
    home[k] = cj * nx + ci;
    ++start[home[k] + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < edges.size(); ++k) items[fill[home[k]]++] = static_cast<int>(k);
  std::vector<char> drop(edges.size(), 0);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const int a = edges[k][0], b = edges[k][1];
    const int ci = home[k] % nx, cj = home[k] / nx;
    for (int j = std::max(cj - 1, 0); j <= std::min(cj + 1, ny - 1); ++j)
      for (int i = std::max(ci - 1, 0); i <= std::min(ci + 1, nx - 1); ++i)
        for (int q = start[j * nx + i]; q < start[j * nx + i + 1]; ++q) {
          const int m = items[q];
          if (m <= static_cast<int>(k)) continue;
          const int c = edges[m][0], d = edges[m][1];
          if (c == a || c == b || d == a || d == b) continue;
          const int o1 = CGAL::orientation(point(a), point(b), point(c));
          const int o2 = CGAL::orientation(point(a), point(b), point(d));
          const int o3 = CGAL::orientation(point(c), point(d), point(a));
          const int o4 = CGAL::orientation(point(c), point(d), point(b));
          if (o1 * o2 < 0 && o3 * o4 < 0) drop[k] = drop[m] = 1;
        }
  }
  std::size_t write = 0;
  for (std::size_t k = 0; k < edges.size(); ++k)
    if (!drop[k]) edges[write++] = edges[k];
  const int dropped = static_cast<int>(edges.size() - write);
  edges.resize(write);
  return dropped;
}

}  // namespace

double signedArea(const Vec2& a, const Vec2& b, const Vec2& c) {
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()));
}

double circumradius(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
  const double area = std::abs(signedArea(a, b, c));
  const double longest = std::max({ab, bc, ca});
  if (!(area > 1e-12 * longest * longest)) return std::numeric_limits<double>::infinity();
  return ab * bc * ca / (4.0 * area);
}

double meshArea(const Particles& particles, const FluidMesh& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) area += signedArea(particles.x[t[0]], particles.x[t[1]], particles.x[t[2]]);
  return area;
}

RemeshStats remesh(Particles& particles, FluidMesh& mesh, const RemeshSettings& settings, double dt) {
  Workspace& ws = t_workspace;
  RemeshStats stats;

  auto start = std::chrono::steady_clock::now();
  const bool haveMesh = meshMatches(particles, mesh);
  if (haveMesh) stats.areaBefore = meshArea(particles, mesh);
  ws.surfaceTriangles.clear();
  if (haveMesh) collectSurfaceTriangles(particles, mesh, ws.surfaceTriangles);
  ws.previousDomain.clear();
  if (haveMesh && settings.domainMemory) {
    double hMax = 0;
    for (double hi : particles.h) hMax = std::max(hMax, hi);
    ws.previousDomain.build(particles, mesh, hMax);
  }
  std::pair<int, int> added{0, 0};
  ws.nodeArea.clear();
  ws.splitEdges.clear();
  if (settings.addRemoveNodes && haveMesh) added = addNodes(particles, mesh, settings, ws);
  // The previous boundary as constraints (indices before removal): split edges as their two halves (addNodes
  // splits boundary edges in their order).
  ws.constraints.clear();
  if (settings.boundaryConstraints && haveMesh) {
    std::size_t split = 0;
    for (const auto& e : mesh.boundaryEdges) {
      // Free-surface edges only: an edge with a wall node is a contact line, which slides along the wall.
      if (particles.isWall(e[0]) || particles.isWall(e[1])) continue;
      if (split < ws.splitEdges.size() && ws.splitEdges[split][0] == e[0] && ws.splitEdges[split][1] == e[1]) {
        ws.constraints.push_back({e[0], ws.splitEdges[split][2]});
        ws.constraints.push_back({ws.splitEdges[split][2], e[1]});
        ++split;
      } else {
        ws.constraints.push_back(e);
      }
    }
  }
  stats.added = added.first + added.second;
  const std::size_t n = particles.size();
  ws.surface.assign(n, false);
  if (haveMesh)
    for (std::size_t i = 0; i < mesh.freeSurface.size(); ++i) ws.surface[i] = exposed(mesh, i);
  std::fill(ws.surface.end() - added.second, ws.surface.end(), true);  // midpoints of surface edges
  ws.remove.assign(n, false);
  stats.droppedOutside = flagOutside(particles, settings, ws.remove);
  for (std::size_t i = 0; i < std::min(n, ws.nodeArea.size()); ++i)
    if (ws.remove[i]) stats.areaDropped += ws.nodeArea[i];
  if (settings.addRemoveNodes) stats.removed = flagTooClose(particles, ws.surface, settings, ws.grid, ws.remove, ws.nodeArea, stats.absorbed);
  if (stats.removed + stats.droppedOutside > 0) {
    if (!stats.absorbed.empty() || !ws.constraints.empty()) {
      std::vector<int> newIndex(n, -1);
      int next = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (!ws.remove[i]) newIndex[i] = next++;
      for (WallAbsorption& w : stats.absorbed) w.wallParticle = newIndex[w.wallParticle];
      // Constraints of removed nodes go: the boundary there is the alpha test's again.
      std::size_t write = 0;
      for (const auto& e : ws.constraints)
        if (newIndex[e[0]] >= 0 && newIndex[e[1]] >= 0) ws.constraints[write++] = {newIndex[e[0]], newIndex[e[1]]};
      ws.constraints.resize(write);
    }
    if (settings.recordCreatedArea && haveMesh) {
      particles.areaDebt.resize(n, 0.0);
      // A removed boundary node's own change of the domain (the chord prev -> next replaces prev -> i -> next on
      // the counter-clockwise boundary: -signedArea(prev, i, next), < 0 at a crest) goes to prev and next; then
      // each removed node hands its debt to its nearest kept fluid neighbour in the previous mesh.
      std::vector<int> nextOf(n, -1), prevOf(n, -1);
      for (const auto& e : mesh.boundaryEdges) {
        nextOf[e[0]] = nextOf[e[0]] == -1 ? e[1] : -2;
        prevOf[e[1]] = prevOf[e[1]] == -1 ? e[0] : -2;
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (!ws.remove[i] || particles.isWall(i) || nextOf[i] < 0 || prevOf[i] < 0) continue;
        const int a = prevOf[i], b = nextOf[i];
        const double change = -signedArea(particles.x[a], particles.x[i], particles.x[b]);
        const int fluid = int(!particles.isWall(a)) + int(!particles.isWall(b));
        if (fluid == 0) continue;
        for (int k : {a, b})
          if (!particles.isWall(k)) particles.areaDebt[k] += change / fluid;
        stats.createdArea += change;
      }
      std::vector<int> recipient(n, -1);
      std::vector<double> best(n, std::numeric_limits<double>::infinity());
      for (const auto& t : mesh.triangles)
        for (int i : t) {
          if (!ws.remove[i] || particles.areaDebt[i] == 0) continue;
          for (int k : t) {
            if (k == i || ws.remove[k] || particles.isWall(k)) continue;
            const double d = (particles.x[k] - particles.x[i]).squaredNorm();
            if (d < best[i]) {
              best[i] = d;
              recipient[i] = k;
            }
          }
        }
      for (std::size_t i = 0; i < n; ++i) {
        if (!ws.remove[i] || particles.areaDebt[i] == 0) continue;
        if (recipient[i] >= 0)
          particles.areaDebt[recipient[i]] += particles.areaDebt[i];
        else
          stats.debtDropped += particles.areaDebt[i];
      }
    } else if (particles.areaDebt.size() == n) {
      for (std::size_t i = 0; i < n; ++i)
        if (ws.remove[i]) stats.debtDropped += particles.areaDebt[i];
    }
    particles.erase(ws.remove);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (!ws.remove[i]) ws.surface[kept++] = ws.surface[i];
    ws.surface.resize(kept);
  }
  if (!haveMesh) ws.surface.clear();
  stats.addRemoveSeconds = secondsSince(start);

  start = std::chrono::steady_clock::now();
  ws.points.clear();
  ws.points.reserve(particles.size());
  for (std::size_t i = 0; i < particles.size(); ++i)
    if (isFinite(particles.x[i]))
      ws.points.emplace_back(Point(particles.x[i].x(), particles.x[i].y()), static_cast<unsigned>(i));
  bool constrained = false;
  if (!ws.constraints.empty()) {
    ws.constrained.clear();
    ws.constrained.insert(ws.points.begin(), ws.points.end());
    stats.merged = static_cast<int>(ws.points.size() - ws.constrained.number_of_vertices());
    ws.handles.assign(particles.size(), ConstrainedDelaunay::Vertex_handle());
    for (auto v = ws.constrained.finite_vertices_begin(); v != ws.constrained.finite_vertices_end(); ++v)
      ws.handles[v->info()] = v;
    // A merged duplicate has no vertex of its own: its constraints go.
    std::size_t write = 0;
    for (const auto& e : ws.constraints)
      if (e[0] != e[1] && ws.handles[e[0]] != ConstrainedDelaunay::Vertex_handle() &&
          ws.handles[e[1]] != ConstrainedDelaunay::Vertex_handle() && ws.handles[e[0]]->info() == static_cast<unsigned>(e[0]) &&
          ws.handles[e[1]]->info() == static_cast<unsigned>(e[1]))
        ws.constraints[write++] = e;
    ws.constraints.resize(write);
    stats.constraintsCrossing = dropCrossingConstraints(particles, ws.constraints);
    try {
      for (const auto& e : ws.constraints) ws.constrained.insert_constraint(ws.handles[e[0]], ws.handles[e[1]]);
      constrained = true;
      stats.constraints = static_cast<int>(ws.constraints.size());
    } catch (const std::exception&) {
      stats.constraintFallbacks = 1;  // plain Delaunay below
    }
  }
  if (!constrained) {
    ws.triangulation.clear();
    ws.triangulation.insert(ws.points.begin(), ws.points.end());
    stats.merged = static_cast<int>(ws.points.size() - ws.triangulation.number_of_vertices());
  }
  stats.triangulationSeconds = secondsSince(start);

  start = std::chrono::steady_clock::now();
  ws.created.clear();
  std::vector<std::pair<int, double>>* created = settings.recordCreatedArea && haveMesh ? &ws.created : nullptr;
  stats.voidsFilled = constrained ? extractMesh(particles, ws.constrained, settings, ws.surface, ws.surfaceTriangles,
                                                ws.previousDomain, mesh, stats, dt, created)
                                  : extractMesh(particles, ws.triangulation, settings, ws.surface, ws.surfaceTriangles,
                                                ws.previousDomain, mesh, stats, dt, created);
  if (settings.recordCreatedArea) {
    particles.areaDebt.resize(particles.size(), 0.0);
    for (const auto& [k, area] : ws.created) {
      particles.areaDebt[k] += area;
      stats.createdArea += area;
    }
  }
  stats.alphaShapeSeconds = secondsSince(start);
  stats.areaUncorrected = meshArea(particles, mesh);
  if (std::getenv("PFSI_BCDIAG"))
    std::fprintf(stderr, "BCDIAG %d %d %d %d %d %.6e %.6e %d %.6e %.6e %.6e %.6e %.6e\n", stats.constraints, stats.constraintsCrossing,
                 stats.constraintFallbacks, stats.removed, stats.added, stats.areaBefore, stats.areaUncorrected,
                 stats.voidsFilled, g_diagInsideRejected, g_diagInsideAlpha, g_diagInsideWall, stats.contactArea, stats.filledArea);
  if (std::getenv("PFSI_BCDIAG")) {
    double debt = 0, flying = 0;
    for (std::size_t i = 0; i < particles.areaDebt.size(); ++i) {
      debt += particles.areaDebt[i];
      if (i < mesh.inMesh.size() && !mesh.inMesh[i]) flying += particles.areaDebt[i];
    }
    std::fprintf(stderr, "DEBT %.6e %.6e %.6e %.6e\n", stats.createdArea, stats.debtDropped, debt, flying);
  }
  g_diagInsideRejected = g_diagInsideAlpha = g_diagInsideWall = 0;
  if (settings.conserveArea && haveMesh && stats.areaBefore > 0) {
    start = std::chrono::steady_clock::now();
    stats.areaCorrection = redistributeArea(particles, mesh, stats.areaBefore - stats.areaDropped, 0.05, ws.gradient);
    stats.addRemoveSeconds += secondsSince(start);
  }
  return stats;
}

double bareDelaunaySeconds(const std::vector<Vec2>& points) {
  std::vector<Point> cgalPoints;
  cgalPoints.reserve(points.size());
  for (const Vec2& p : points) cgalPoints.emplace_back(p.x(), p.y());
  const auto start = std::chrono::steady_clock::now();
  CGAL::Delaunay_triangulation_2<Kernel> dt;
  dt.insert(cgalPoints.begin(), cgalPoints.end());
  return secondsSince(start);
}

}  // namespace pfsi::fluid
