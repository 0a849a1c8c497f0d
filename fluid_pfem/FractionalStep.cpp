#include "fluid_pfem/FractionalStep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/Checkpoint.hpp"
#include "fluid_pfem/PspgElement.hpp"

namespace pfsi::fluid {

namespace {

/// The solver's timers are CPU time of the calling thread: on the shared machine wall time mostly measures the load.
using Clock = ThreadCpuClock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

bool PressureSplit::setup(const RowMatrixView& K, const std::vector<char>& isPressure, const std::vector<Vec2>& x,
                          const std::vector<std::array<int, 3>>& triangles, const std::vector<double>& elementDensity,
                          const std::vector<int>& nodePressure, double dt, double* analysisSeconds,
                          double* factorSeconds, const std::vector<double>& boundaryDiagonal,
                          const Eigen::VectorXd* predictorDiagonal, const std::vector<char>& wideNodes,
                          const std::vector<char>& wideUnknowns) {
  const int n = static_cast<int>(K.rows());
  m_isPressure = isPressure;
  m_velocity.clear();
  m_pressure.clear();
  m_local.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    m_local[i] = static_cast<int>(isPressure[i] ? m_pressure.size() : m_velocity.size());
    (isPressure[i] ? m_pressure : m_velocity).push_back(i);
  }
  const int nv = static_cast<int>(m_velocity.size()), np = static_cast<int>(m_pressure.size());
  m_hasPressure = np > 0;

  // Block patterns straight from K's compressed rows: a block's rows are K's rows of one kind in increasing order
  // and, within a row, its columns are K's columns of one kind in increasing order, so each block comes out
  // compressed and sorted by one pass over K, and splitBlocks() refills the values by the same pass. The pp block
  // is stored by columns for CHOLMOD: K's pattern is structurally symmetric, so its rows are its columns.
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  const char* kind = m_isPressure.data();
  const int* local = m_local.data();
  int counts[4] = {0, 0, 0, 0};  // vv (unused), vp, pv, pp
  for (int r = 0; r < n; ++r) {
    const int row = kind[r] ? 2 : 0;
    for (int k = outer[r]; k < outer[r + 1]; ++k) ++counts[row + (kind[inner[k]] ? 1 : 0)];
  }
  m_gradient.resize(nv, np);
  m_gradient.resizeNonZeros(counts[1]);
  m_divergence.resize(np, nv);
  m_divergence.resizeNonZeros(counts[2]);
  m_laplacian.resize(np, np);
  m_laplacian.resizeNonZeros(counts[3]);
  int* blockInner[4] = {nullptr, m_gradient.innerIndexPtr(), m_divergence.innerIndexPtr(),
                        m_laplacian.innerIndexPtr()};
  int* blockOuter[4] = {nullptr, m_gradient.outerIndexPtr(), m_divergence.outerIndexPtr(),
                        m_laplacian.outerIndexPtr()};
  for (int block = 1; block < 4; ++block) blockOuter[block][0] = 0;
  int fill[4] = {0, 0, 0, 0};
  m_fromK[0].resize(counts[1]);
  m_fromK[1].resize(counts[2]);
  for (int r = 0; r < n; ++r) {
    const int row = kind[r] ? 2 : 0;
    for (int k = outer[r]; k < outer[r + 1]; ++k) {
      const int block = row + (kind[inner[k]] ? 1 : 0);
      if (block == 1 || block == 2) m_fromK[block - 1][fill[block]] = k;
      if (block != 0) blockInner[block][fill[block]++] = local[inner[k]];
    }
    // Close the row of the blocks whose rows are of r's kind.
    if (row) {
      blockOuter[2][local[r] + 1] = fill[2];
      blockOuter[3][local[r] + 1] = fill[3];
    } else {
      blockOuter[1][local[r] + 1] = fill[1];
    }
  }
  // Each pressure's node (the key its elimination rank is kept under from step to step; without nodePressure, its
  // index past the nodes).
  m_pressureKey.resize(np);
  for (int i = 0; i < np; ++i) m_pressureKey[i] = -1 - i;
  for (std::size_t a = 0; a < nodePressure.size(); ++a)
    if (nodePressure[a] >= 0 && nodePressure[a] < n && isPressure[nodePressure[a]])
      m_pressureKey[m_local[nodePressure[a]]] =
          a < m_nodeKeys.size() ? m_nodeKeys[a] : static_cast<std::int64_t>(a);
  m_groupsK.build(outer, inner, n);
  m_groupsGradient.build(m_gradient.outerIndexPtr(), m_gradient.innerIndexPtr(), nv);
  m_groupsDivergence.build(m_divergence.outerIndexPtr(), m_divergence.innerIndexPtr(), np);
  if (!m_hasPressure) return true;
  if (predictorDiagonal) {
    // The Schur complement of the lumped-inertia system, P = G^T A_d^-1 G + S (G = -K_vp, S = -K_pp symmetrized):
    // exact for an inviscid step (A = A_d) with D = G^T, and at a weak free surface it holds the boundary part of
    // the pressure gradient that the compact Laplacian misses. Values of K's blocks as they are now.
    splitBlocks(K, *predictorDiagonal);
    buildSchurLaplacian(K, x, triangles, elementDensity, nodePressure, dt, wideNodes, wideUnknowns);
  } else {
    buildCompactLaplacian(x, triangles, elementDensity, nodePressure, dt, boundaryDiagonal);
  }
  return factorizeLaplacian(analysisSeconds, factorSeconds);
}

void PressureSplit::buildCompactLaplacian(const std::vector<Vec2>& x, const std::vector<std::array<int, 3>>& triangles,
                                          const std::vector<double>& elementDensity,
                                          const std::vector<int>& nodePressure, double dt,
                                          const std::vector<double>& boundaryDiagonal) {
  std::fill(m_laplacian.valuePtr(), m_laplacian.valuePtr() + m_laplacian.nonZeros(), 0.0);
  addCompactLaplacian(m_laplacian.outerIndexPtr(), m_laplacian.innerIndexPtr(), m_laplacian.valuePtr(), x, triangles,
                      elementDensity, nodePressure, dt, nullptr);
  const int* pOuter = m_laplacian.outerIndexPtr();
  const int* pInner = m_laplacian.innerIndexPtr();
  double* values = m_laplacian.valuePtr();
  for (std::size_t a = 0; a < boundaryDiagonal.size(); ++a) {
    const int g = nodePressure[a];
    if (g < 0 || boundaryDiagonal[a] == 0) continue;
    const int c = m_local[g];
    const int* pos = std::lower_bound(pInner + pOuter[c], pInner + pOuter[c + 1], c);
    values[pos - pInner] += boundaryDiagonal[a];
  }
}

void PressureSplit::addCompactLaplacian(const int* pOuter, const int* pInner, double* values,
                                        const std::vector<Vec2>& x, const std::vector<std::array<int, 3>>& triangles,
                                        const std::vector<double>& elementDensity,
                                        const std::vector<int>& nodePressure, double dt,
                                        const std::vector<char>* skipNodes) const {
  // Pressure Laplacian P = sum_e (dt / rho_e) A_e gradN_b . gradN_c on the pattern (pOuter, pInner), which holds
  // the pp pattern.
  for (std::size_t e = 0; e < triangles.size(); ++e) {
    const auto& t = triangles[e];
    int nodeLocal[3];
    bool any = false;
    for (int a = 0; a < 3; ++a) {
      const int g = nodePressure[t[a]];
      nodeLocal[a] = g >= 0 ? m_local[g] : -1;
      any = any || g >= 0;
    }
    if (!any) continue;
    if (skipNodes && (*skipNodes)[t[0]] && (*skipNodes)[t[1]] && (*skipNodes)[t[2]]) continue;
    const TriangleGeometry geo = triangleGeometry(x[t[0]], x[t[1]], x[t[2]]);
    const double factor = dt / elementDensity[e] * geo.area;
    for (int b = 0; b < 3; ++b) {
      if (nodeLocal[b] < 0) continue;
      for (int c = 0; c < 3; ++c) {
        if (nodeLocal[c] < 0) continue;
        const int* column = pInner + pOuter[nodeLocal[c]];
        const int* pos = std::lower_bound(column, pInner + pOuter[nodeLocal[c] + 1], nodeLocal[b]);
        values[pos - pInner] += factor * geo.gradN.row(b).dot(geo.gradN.row(c));
      }
    }
  }
}

void PressureSplit::buildSchurLaplacian(const RowMatrixView& K, const std::vector<Vec2>& x,
                                        const std::vector<std::array<int, 3>>& triangles,
                                        const std::vector<double>& elementDensity,
                                        const std::vector<int>& nodePressure, double dt,
                                        const std::vector<char>& wideNodes, const std::vector<char>& wideUnknowns) {
  // P = C + G_w^T A_d^-1 G_w + S_w: C the compact Laplacian of the elements not wholly made of wide nodes, G_w the
  // gradient's rows of the wide velocity unknowns, S_w = -K_pp symmetrized between wide pressures (the lumped
  // Schur complement: every unknown wide, no C). Built column by column from the blocks' rows and the elements
  // around each pressure's node: per entry the same terms in the same order as the sparse expression
  // C + G_w^T A_d^-1 G_w + 0.5 (S_w + S_w^T) it replaces (whose copies, transposes and prunes were 5 % of a dam
  // break step), exact zeros dropped.
  const int np = static_cast<int>(m_pressure.size()), nv = static_cast<int>(m_velocity.size());
  const bool all = wideUnknowns.empty();
  std::vector<char>& wideVelocity = m_wideVelocity;
  std::vector<char>& widePressure = m_widePressure;
  wideVelocity.assign(nv, 1);
  widePressure.assign(np, 1);
  if (!all) {
    for (int k = 0; k < nv; ++k) wideVelocity[k] = wideUnknowns[m_velocity[k]] != 0;
    for (int i = 0; i < np; ++i) widePressure[i] = wideUnknowns[m_pressure[i]] != 0;
  }
  // The pp pattern (setup()'s m_laplacian) and its values -K_pp^T (K's pp rows read as columns).
  m_ppOuter.assign(m_laplacian.outerIndexPtr(), m_laplacian.outerIndexPtr() + np + 1);
  m_ppInner.assign(m_laplacian.innerIndexPtr(), m_laplacian.innerIndexPtr() + m_laplacian.nonZeros());
  m_ppValues.resize(m_ppInner.size());
  {
    const int* outer = K.outerIndexPtr();
    const int* inner = K.innerIndexPtr();
    const double* kValues = K.valuePtr();
    const char* kind = m_isPressure.data();
    double* pp = m_ppValues.data();
    for (int r = 0; r < static_cast<int>(K.rows()); ++r)
      if (kind[r])
        for (int k = outer[r]; k < outer[r + 1]; ++k)
          if (kind[inner[k]]) *pp++ = -kValues[k];
  }
  // C's elements: (dt / rho) A and grad N of those that enter, listed by node in increasing element order.
  std::vector<int>& pressureNode = m_pressureNode;
  pressureNode.assign(np, -1);
  for (std::size_t a = 0; a < nodePressure.size(); ++a)
    if (nodePressure[a] >= 0) pressureNode[m_local[nodePressure[a]]] = static_cast<int>(a);
  const std::size_t nodes = nodePressure.size();
  std::vector<int>& elementStart = m_elementStart;
  std::vector<int>& elementsAround = m_elementsAround;
  elementStart.assign(nodes + 1, 0);
  elementsAround.clear();
  m_elementFactor.resize(all ? 0 : triangles.size());
  m_elementGradient.resize(all ? 0 : triangles.size());
  m_elementEnters.assign(all ? 0 : triangles.size(), 0);
  if (!all) {
    for (std::size_t e = 0; e < triangles.size(); ++e) {
      const auto& t = triangles[e];
      const bool any = nodePressure[t[0]] >= 0 || nodePressure[t[1]] >= 0 || nodePressure[t[2]] >= 0;
      if (!any || (wideNodes[t[0]] && wideNodes[t[1]] && wideNodes[t[2]])) continue;
      const TriangleGeometry geo = triangleGeometry(x[t[0]], x[t[1]], x[t[2]]);
      m_elementEnters[e] = 1;
      m_elementFactor[e] = dt / elementDensity[e] * geo.area;
      m_elementGradient[e] = geo.gradN;
      for (int a : t) ++elementStart[a + 1];
    }
    for (std::size_t a = 0; a < nodes; ++a) elementStart[a + 1] += elementStart[a];
    elementsAround.resize(elementStart[nodes]);
    std::vector<int>& fill = m_stamp;
    fill.assign(elementStart.begin(), elementStart.end() - 1);
    for (std::size_t e = 0; e < triangles.size(); ++e)
      if (m_elementEnters[e])
        for (int k = 0; k < 3; ++k) elementsAround[fill[triangles[e][k]]++] = static_cast<int>(3 * e + k);
  }
  const int* gOuter = m_gradient.outerIndexPtr();
  const int* gInner = m_gradient.innerIndexPtr();
  const double* gValues = m_gradient.valuePtr();
  const int* dOuter = m_divergence.outerIndexPtr();
  const int* dInner = m_divergence.innerIndexPtr();
  std::vector<int>& stamp = m_stamp;
  stamp.assign(np, -1);
  std::vector<int>& position = m_position;  // row -> its place in the column being built
  position.resize(np);
  std::vector<int>& rows = m_columnRows;
  std::vector<double>& compact = m_columnCompact;
  std::vector<double>& product = m_columnProduct;
  std::vector<double>& half = m_columnHalf;
  std::vector<int>& outer = m_schurOuter;
  std::vector<int>& inner = m_schurInner;
  std::vector<double>& values = m_schurValues;
  outer.assign(np + 1, 0);
  inner.clear();
  values.clear();
  for (int j = 0; j < np; ++j) {
    rows.clear();
    auto place = [&](int i) {
      if (stamp[i] == j) return position[i];
      stamp[i] = j;
      position[i] = static_cast<int>(rows.size());
      rows.push_back(i);
      return position[i];
    };
    for (int q = m_ppOuter[j]; q < m_ppOuter[j + 1]; ++q) place(m_ppInner[q]);
    const std::size_t ppRows = rows.size();
    compact.assign(ppRows, 0.0);
    half.assign(ppRows, 0.0);
    product.assign(ppRows, 0.0);
    // G_w^T A_d^-1 G_w: (G_ki d_k) G_kj over the wide rows k coupled to j, in increasing k.
    for (int q = dOuter[j]; q < dOuter[j + 1]; ++q) {
      const int k = dInner[q];
      if (!wideVelocity[k]) continue;
      double gkj = 0;
      for (int g = gOuter[k]; g < gOuter[k + 1]; ++g)
        if (gInner[g] == j) gkj = gValues[g];
      const double d = m_inverseDiagonal(k);
      for (int g = gOuter[k]; g < gOuter[k + 1]; ++g) {
        const int at = place(gInner[g]);
        if (static_cast<std::size_t>(at) >= product.size()) {
          product.push_back(0.0);
          compact.push_back(0.0);
          half.push_back(0.0);
        }
        product[at] += gValues[g] * d * gkj;
      }
    }
    // C: the elements around j's node, in increasing order.
    if (!all && pressureNode[j] >= 0) {
      const int node = pressureNode[j];
      for (int q = elementStart[node]; q < elementStart[node + 1]; ++q) {
        const int e = elementsAround[q] / 3, c = elementsAround[q] % 3;
        const auto& t = triangles[e];
        const auto& gradN = m_elementGradient[e];
        for (int b = 0; b < 3; ++b) {
          const int g = nodePressure[t[b]];
          if (g < 0) continue;
          compact[position[m_local[g]]] += m_elementFactor[e] * gradN.row(b).dot(gradN.row(c));
        }
      }
    }
    // S_w between wide pressures.
    if (widePressure[j])
      for (int q = m_ppOuter[j]; q < m_ppOuter[j + 1]; ++q) {
        const int i = m_ppInner[q];
        if (!widePressure[i]) continue;
        const int mirror = static_cast<int>(
            std::lower_bound(m_ppInner.begin() + m_ppOuter[i], m_ppInner.begin() + m_ppOuter[i + 1], j) -
            m_ppInner.begin());
        half[position[i]] = 0.5 * (m_ppValues[q] + m_ppValues[mirror]);
      }
    // The column, rows in increasing order, without exact zeros.
    const std::size_t begin = inner.size();
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const double v = (compact[r] + product[r]) + half[r];
      if (v == 0) continue;
      std::size_t at = inner.size();
      inner.push_back(rows[r]);
      values.push_back(v);
      for (; at > begin && inner[at - 1] > rows[r]; --at) {  // insertion: a handful of rows
        inner[at] = inner[at - 1];
        values[at] = values[at - 1];
      }
      inner[at] = rows[r];
      values[at] = v;
    }
    outer[j + 1] = static_cast<int>(inner.size());
  }
  m_laplacian.resize(np, np);
  m_laplacian.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), m_laplacian.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), m_laplacian.innerIndexPtr());
  std::copy(values.begin(), values.end(), m_laplacian.valuePtr());
}

void PressureSplit::archive(Archive& a) {
  a.io("split.rank_by_key", m_rankByKey);
  a.io("split.fresh_fill", m_freshFill);
  a.io("split.fresh_flops", m_freshFlops);
  a.io("split.fill", m_fill);
  a.io("split.flops", m_flops);
  a.io("split.orderings", m_orderings);
  a.io("split.analyses", m_analyses);
  if (a.loading()) m_analyzed = false;
}

int PressureSplit::carriedRank(std::int64_t key) const {
  const auto it = std::lower_bound(m_rankByKey.begin(), m_rankByKey.end(), std::make_pair(key, -1));
  return it != m_rankByKey.end() && it->first == key ? it->second : -1;
}

bool PressureSplit::orderLaplacian(bool fresh) {
  const int np = static_cast<int>(m_laplacian.cols());
  m_order.resize(np);
  if (fresh) {
    cholmod_sparse A = Eigen::viewAsCholmod(m_laplacian);
    A.stype = -1;  // the lower triangle
    if (!cholmod_amd(&A, nullptr, 0, m_order.data(), &m_cholesky.cholmod())) return false;
    m_rankByKey.resize(np);
    for (int k = 0; k < np; ++k) m_rankByKey[k] = {m_pressureKey[m_order[k]], k};
    std::sort(m_rankByKey.begin(), m_rankByKey.end());
    ++m_orderings;
  } else {
    // By the carried rank (m_carried, factorizeLaplacian()); pressures without one first, in index order
    // (eliminated first, a pressure's fill stays among its neighbours).
    std::vector<int>& atRank = m_atRank;
    atRank.assign(m_rankByKey.size(), -1);
    int k = 0;
    for (int i = 0; i < np; ++i) {
      if (m_carried[i] < 0)
        m_order[k++] = i;
      else
        atRank[m_carried[i]] = i;
    }
    for (int i : atRank)
      if (i >= 0) m_order[k++] = i;
    if (k != np) return orderLaplacian(true);  // two pressures under one key: no carried order
  }
  m_inverseOrder.resize(np);
  for (int k = 0; k < np; ++k) m_inverseOrder[m_order[k]] = k;

  // The upper triangle of the permuted operator, from m_laplacian's lower triangle (the part CHOLMOD read when it
  // ordered P itself), each column's rows sorted.
  const int* lOuter = m_laplacian.outerIndexPtr();
  const int* lInner = m_laplacian.innerIndexPtr();
  const double* lValues = m_laplacian.valuePtr();
  std::vector<int>& count = m_permutedCount;
  count.assign(np + 1, 0);
  for (int j = 0; j < np; ++j)
    for (int q = lOuter[j]; q < lOuter[j + 1]; ++q)
      if (lInner[q] >= j) ++count[std::max(m_inverseOrder[lInner[q]], m_inverseOrder[j]) + 1];
  for (int c = 0; c < np; ++c) count[c + 1] += count[c];
  m_permuted.resize(np, np);
  m_permuted.resizeNonZeros(count[np]);
  int* pOuter = m_permuted.outerIndexPtr();
  int* pInner = m_permuted.innerIndexPtr();
  double* pValues = m_permuted.valuePtr();
  std::copy(count.begin(), count.end(), pOuter);
  for (int j = 0; j < np; ++j)
    for (int q = lOuter[j]; q < lOuter[j + 1]; ++q) {
      const int i = lInner[q];
      if (i < j) continue;
      const int r = m_inverseOrder[i], c = m_inverseOrder[j];
      const int column = std::max(r, c);
      pInner[count[column]] = std::min(r, c);
      pValues[count[column]++] = lValues[q];
    }
  for (int c = 0; c < np; ++c)  // insertion sort: a handful of rows per column
    for (int q = pOuter[c] + 1; q < pOuter[c + 1]; ++q) {
      const int row = pInner[q];
      const double value = pValues[q];
      int k = q;
      for (; k > pOuter[c] && pInner[k - 1] > row; --k) {
        pInner[k] = pInner[k - 1];
        pValues[k] = pValues[k - 1];
      }
      pInner[k] = row;
      pValues[k] = value;
    }
  return true;
}

bool PressureSplit::factorizeLaplacian(double* analysisSeconds, double* factorSeconds) {
  const int np = static_cast<int>(m_laplacian.cols());
  cholmod_common& common = m_cholesky.cholmod();
  common.print = 0;  // a singular or indefinite operator is reported through the status, not printed
  // CHOLMOD factorizes m_permuted as given: the natural order, no postordering (the fill-reducing order is ours).
  common.nmethods = 1;
  common.method[0].ordering = CHOLMOD_NATURAL;
  common.postorder = 0;
  auto start = Clock::now();

  // The elimination order. A remeshed step's Laplacian differs from the last one by a few edges, so the last AMD
  // ordering, carried by node, keeps nearly all its quality (docs/fluid.md "Fractional step"). AMD runs again when
  // more than kNewPressureFraction of the pressures have no rank, or when the carried order's factor would need
  // kFillGrowth more nonzeros or kFlopGrowth more flops per entry of P than the last AMD ordering's.
  constexpr double kNewPressureFraction = 0.05;
  constexpr double kFillGrowth = 1.3;
  constexpr double kFlopGrowth = 2.0;
  int unranked = 0;
  m_carried.resize(np);
  for (int i = 0; i < np; ++i) {
    m_carried[i] = carriedRank(m_pressureKey[i]);
    unranked += m_carried[i] < 0;
  }
  bool fresh = m_rankByKey.empty() || unranked > kNewPressureFraction * np;
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!orderLaplacian(fresh)) return false;
    // The symbolic analysis (elimination tree, column counts) when the permuted pattern changed.
    const int* pOuter = m_permuted.outerIndexPtr();
    const int* pInner = m_permuted.innerIndexPtr();
    const bool samePattern =
        m_analyzed && m_analyzedOuter.size() == static_cast<std::size_t>(np + 1) &&
        std::equal(m_analyzedOuter.begin(), m_analyzedOuter.end(), pOuter) &&
        m_analyzedInner.size() == static_cast<std::size_t>(m_permuted.nonZeros()) &&
        std::equal(m_analyzedInner.begin(), m_analyzedInner.end(), pInner);
    if (samePattern) break;
    m_cholesky.analyzePattern(m_permuted);
    m_analyzedOuter.assign(pOuter, pOuter + np + 1);
    m_analyzedInner.assign(pInner, pInner + m_permuted.nonZeros());
    m_analyzed = true;
    ++m_analyses;
    const double entries = std::max<double>(1.0, static_cast<double>(m_permuted.nonZeros()));
    m_fill = common.lnz / entries;
    m_flops = common.fl / entries;
    if (fresh) {
      m_freshFill = m_fill;
      m_freshFlops = m_flops;
      break;
    }
    if (m_fill <= kFillGrowth * m_freshFill && m_flops <= kFlopGrowth * m_freshFlops) break;
    fresh = true;  // the carried order has aged: AMD on this step's pattern
  }
  *analysisSeconds += secondsSince(start);
  start = Clock::now();
  m_cholesky.factorize(m_permuted);
  *factorSeconds += secondsSince(start);
  return m_cholesky.info() == Eigen::Success;
}

void PressureSplit::splitBlocks(const RowMatrixView& K, const Eigen::VectorXd& predictorDiagonal) {
  // The blocks' entries at their places in K (setup()'s lists, in increasing order).
  const double* values = K.valuePtr();
  double* gradient = m_gradient.valuePtr();
  double* divergence = m_divergence.valuePtr();
  for (std::size_t q = 0; q < m_fromK[0].size(); ++q) gradient[q] = values[m_fromK[0][q]];
  for (std::size_t q = 0; q < m_fromK[1].size(); ++q) divergence[q] = values[m_fromK[1][q]];
  const Eigen::Index nv = static_cast<Eigen::Index>(m_velocity.size());
  m_inverseDiagonal.resize(nv);
  for (Eigen::Index i = 0; i < nv; ++i) {
    const double d = predictorDiagonal(m_velocity[i]);
    m_inverseDiagonal(i) = d != 0 ? 1 / d : 0.0;
  }
}

void RowGroups::build(const int* outer, const int* inner, int rows) {
  m_groups.clear();
  for (int i = 0; i < rows;) {
    const int length = outer[i + 1] - outer[i];
    int size = 1;
    while (size < 3 && i + size < rows && outer[i + size + 1] - outer[i + size] == length &&
           std::equal(inner + outer[i], inner + outer[i + 1], inner + outer[i + size]))
      ++size;
    m_groups.push_back(i);
    i += size;
  }
  m_groups.push_back(rows);
}

namespace {

/// y (Assign: y = t; Negate: y -= t; else y += t).
template <bool Negate, bool Assign>
inline void finish(double& y, double t) {
  if (Assign)
    y = t;
  else if (Negate)
    y -= t;
  else
    y += t;
}

}  // namespace

template <bool Negate, bool Assign>
void RowGroups::accumulate(const int* outer, const int* inner, const double* values, const double* x,
                           double* y) const {
  // Each row's sum is split into interleaved partial sums (two per row in groups of two or three rows, four for a
  // single row) added at the end: independent addition chains, so the loop is not bound by the latency of one
  // chain of additions (docs/fluid.md "How the products are computed"). Deterministic; it differs from a
  // sequential sum by round-off.
  for (std::size_t g = 0; g + 1 < m_groups.size(); ++g) {
    const int i = m_groups[g], size = m_groups[g + 1] - i;
    const int* columns = inner + outer[i];
    const int length = outer[i + 1] - outer[i];
    const double* v0 = values + outer[i];
    int q = 0;
    if (size == 3) {
      const double* v1 = values + outer[i + 1];
      const double* v2 = values + outer[i + 2];
      double a0 = 0, a1 = 0, a2 = 0, b0 = 0, b1 = 0, b2 = 0;
      for (; q + 1 < length; q += 2) {
        const double xa = x[columns[q]], xb = x[columns[q + 1]];
        a0 += v0[q] * xa;
        a1 += v1[q] * xa;
        a2 += v2[q] * xa;
        b0 += v0[q + 1] * xb;
        b1 += v1[q + 1] * xb;
        b2 += v2[q + 1] * xb;
      }
      if (q < length) {
        const double xa = x[columns[q]];
        a0 += v0[q] * xa;
        a1 += v1[q] * xa;
        a2 += v2[q] * xa;
      }
      finish<Negate, Assign>(y[i], a0 + b0);
      finish<Negate, Assign>(y[i + 1], a1 + b1);
      finish<Negate, Assign>(y[i + 2], a2 + b2);
    } else if (size == 2) {
      const double* v1 = values + outer[i + 1];
      double a0 = 0, a1 = 0, b0 = 0, b1 = 0;
      for (; q + 1 < length; q += 2) {
        const double xa = x[columns[q]], xb = x[columns[q + 1]];
        a0 += v0[q] * xa;
        a1 += v1[q] * xa;
        b0 += v0[q + 1] * xb;
        b1 += v1[q + 1] * xb;
      }
      if (q < length) {
        const double xa = x[columns[q]];
        a0 += v0[q] * xa;
        a1 += v1[q] * xa;
      }
      finish<Negate, Assign>(y[i], a0 + b0);
      finish<Negate, Assign>(y[i + 1], a1 + b1);
    } else {
      double a = 0, b = 0, c = 0, d = 0;
      for (; q + 3 < length; q += 4) {
        a += v0[q] * x[columns[q]];
        b += v0[q + 1] * x[columns[q + 1]];
        c += v0[q + 2] * x[columns[q + 2]];
        d += v0[q + 3] * x[columns[q + 3]];
      }
      for (; q < length; ++q) a += v0[q] * x[columns[q]];
      finish<Negate, Assign>(y[i], (a + b) + (c + d));
    }
  }
}

template void RowGroups::accumulate<false, false>(const int*, const int*, const double*, const double*, double*) const;
template void RowGroups::accumulate<true, false>(const int*, const int*, const double*, const double*, double*) const;
template void RowGroups::accumulate<false, true>(const int*, const int*, const double*, const double*, double*) const;

void PressureSplit::multiply(const RowMatrixView& K, const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.resize(K.rows());
  m_groupsK.accumulate<false, true>(K.outerIndexPtr(), K.innerIndexPtr(), K.valuePtr(), x.data(), y.data());
}

Eigen::VectorXd PressureSplit::apply(const Eigen::VectorXd& r) const {
  Eigen::VectorXd y(r.size());
  applyInto(r, y);
  return y;
}

void PressureSplit::applyInto(const Eigen::VectorXd& r, Eigen::VectorXd& y) const {
  const Eigen::Index nv = static_cast<Eigen::Index>(m_velocity.size());
  const Eigen::Index np = static_cast<Eigen::Index>(m_pressure.size());
  // 1. Momentum predictor on the lumped (diagonal) operator.
  Eigen::VectorXd& velocity = m_workVelocity;
  velocity.resize(nv);
  for (Eigen::Index i = 0; i < nv; ++i) velocity(i) = m_inverseDiagonal(i) * r(m_velocity[i]);
  if (np > 0) {
    // 2. Pressure Poisson: the Schur complement -(S + D A^-1 G) approximated by -P.
    Eigen::VectorXd& rp = m_workPressure;
    rp.resize(np);
    for (Eigen::Index i = 0; i < np; ++i) rp(i) = r(m_pressure[i]);
    // The block products by rows.
    m_groupsDivergence.accumulate<true, false>(m_divergence, velocity.data(), rp.data());
    Eigen::VectorXd& permuted = m_workPermuted;
    permuted.resize(np);
    for (Eigen::Index k = 0; k < np; ++k) permuted(k) = rp(m_order[k]);
    const Eigen::VectorXd solved = m_cholesky.solve(permuted);
    Eigen::VectorXd& pressure = m_workSolved;
    pressure.resize(np);
    for (Eigen::Index k = 0; k < np; ++k) pressure(m_order[k]) = -solved(k);
    m_workGradient.resize(nv);
    m_groupsGradient.accumulate<false, true>(m_gradient, pressure.data(), m_workGradient.data());
    // 3. Velocity correction by the pressure gradient.
    velocity -= m_inverseDiagonal.cwiseProduct(m_workGradient);
    for (Eigen::Index i = 0; i < np; ++i) y(m_pressure[i]) = pressure(i);
  }
  for (Eigen::Index i = 0; i < nv; ++i) y(m_velocity[i]) = velocity(i);
}

int PressureSplit::solve(const RowMatrixView& K, const Eigen::VectorXd& b, const Eigen::VectorXd& predictorDiagonal,
                         Eigen::VectorXd& u, double tolerance, int maxIterations, double continuityScale,
                         Krylov krylov) {
  splitBlocks(K, predictorDiagonal);
  const Eigen::Index n = b.size();
  m_weight.setOnes(n);
  for (std::size_t i = 0; i < m_pressure.size(); ++i) m_weight(m_pressure[i]) = continuityScale;
  return krylov == Krylov::Gmres ? gmres(K, b, u, tolerance, maxIterations)
                                 : bicgstab(K, b, u, tolerance, maxIterations);
}

int PressureSplit::gmres(const RowMatrixView& K, const Eigen::VectorXd& b, Eigen::VectorXd& u, double tolerance,
                         int maxIterations) {
  // GMRES (Saad & Schultz 1986) on the row-weighted system W K u = W b, right-preconditioned by the split B:
  // minimizes |W (b - K u)| over u0 + B W^-1 span{r, (W K B W^-1) r, ...}, one K product and one split per
  // iteration; Givens rotations keep the least-squares residual, whose norm is the stopping test; restarted every
  // kRestart iterations from the true residual.
  constexpr int kRestart = 40;
  const Eigen::Index n = b.size();
  const Eigen::VectorXd inverseWeight = m_weight.cwiseInverse();
  const double bNorm = m_weight.cwiseProduct(b).norm();
  if (bNorm == 0) {
    u.setZero();
    return 0;
  }
  const double target = tolerance * bNorm;
  Eigen::VectorXd work(n), y(n), w(n);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kRestart + 1, kRestart);
  Eigen::VectorXd g(kRestart + 1), cs(kRestart), sn(kRestart);
  m_basis.resize(n, kRestart + 1);
  m_preconditioned.resize(n, kRestart);
  int iterations = 0;
  bool converged = false;
  while (!converged) {
    multiply(K, u, work);
    Eigen::VectorXd r = m_weight.cwiseProduct(b - work);
    const double beta = r.norm();
    if (!std::isfinite(beta)) return -1;
    if (beta <= target) return iterations;
    if (iterations >= maxIterations) return -1;
    m_basis.col(0) = r / beta;
    g.setZero();
    g(0) = beta;
    int j = 0;
    for (; j < kRestart && iterations < maxIterations; ++j) {
      ++iterations;
      work = inverseWeight.cwiseProduct(m_basis.col(j));
      applyInto(work, y);
      m_preconditioned.col(j) = y;
      multiply(K, y, w);
      w.array() *= m_weight.array();
      for (int i = 0; i <= j; ++i) {  // modified Gram-Schmidt
        H(i, j) = w.dot(m_basis.col(i));
        w -= H(i, j) * m_basis.col(i);
      }
      H(j + 1, j) = w.norm();
      for (int i = 0; i < j; ++i) {  // the earlier rotations on the new column
        const double hi = H(i, j);
        H(i, j) = cs(i) * hi + sn(i) * H(i + 1, j);
        H(i + 1, j) = -sn(i) * hi + cs(i) * H(i + 1, j);
      }
      const double radius = std::hypot(H(j, j), H(j + 1, j));
      if (!(radius > 0) || !std::isfinite(radius)) return -1;
      cs(j) = H(j, j) / radius;
      sn(j) = H(j + 1, j) / radius;
      const double subdiagonal = H(j + 1, j);
      H(j, j) = radius;
      H(j + 1, j) = 0;
      g(j + 1) = -sn(j) * g(j);
      g(j) *= cs(j);
      if (std::abs(g(j + 1)) <= target || subdiagonal == 0) {
        converged = true;
        ++j;
        break;
      }
      m_basis.col(j + 1) = w / subdiagonal;
    }
    // u += Z_j z with H_j z = g_j (upper triangular), Z = B W^-1 V the preconditioned basis kept per iteration.
    const Eigen::VectorXd z = H.topLeftCorner(j, j).triangularView<Eigen::Upper>().solve(g.head(j));
    u.noalias() += m_preconditioned.leftCols(j) * z;
    // Converged by the least-squares residual |g_{j+1}| (the true residual in exact arithmetic); a restart starts
    // from the true residual.
    if (!u.allFinite()) return -1;
  }
  return iterations;
}

int PressureSplit::bicgstab(const RowMatrixView& K, const Eigen::VectorXd& b, Eigen::VectorXd& u, double tolerance,
                            int maxIterations) {
  const Eigen::Index n = b.size();
  const Eigen::VectorXd inverseWeight = m_weight.cwiseInverse();
  // BiCGSTAB (van der Vorst 1992), right-preconditioned by the split, on the row-weighted system W K u = W b.
  Eigen::VectorXd r = m_weight.cwiseProduct(b);
  const double bNorm2 = r.squaredNorm();
  if (bNorm2 == 0) {
    u.setZero();
    return 0;
  }
  Eigen::VectorXd work;
  multiply(K, u, work);
  r -= m_weight.cwiseProduct(work);
  const double target2 = tolerance * tolerance * bNorm2;
  if (r.squaredNorm() <= target2) return 0;
  const Eigen::VectorXd r0 = r;
  Eigen::VectorXd p = Eigen::VectorXd::Zero(n), v = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd y(n), z(n), s(n), t(n);
  double rho = 1, alpha = 1, omega = 1;
  for (int it = 1; it <= maxIterations; ++it) {
    const double rhoNew = r0.dot(r);
    if (!std::isfinite(rhoNew) || rhoNew == 0) return -1;
    const double beta = (rhoNew / rho) * (alpha / omega);
    rho = rhoNew;
    p = r + beta * (p - omega * v);
    work = inverseWeight.cwiseProduct(p);
    applyInto(work, y);
    multiply(K, y, v);
    v.array() *= m_weight.array();
    const double r0v = r0.dot(v);
    if (r0v == 0) return -1;
    alpha = rho / r0v;
    s = r - alpha * v;
    if (s.squaredNorm() <= target2) {
      u += alpha * y;
      return 2 * it - 1;  // K products: one in this half-iteration
    }
    work = inverseWeight.cwiseProduct(s);
    applyInto(work, z);
    multiply(K, z, t);
    t.array() *= m_weight.array();
    const double tt = t.squaredNorm();
    omega = tt > 0 ? t.dot(s) / tt : 0.0;
    u += alpha * y + omega * z;
    r = s - omega * t;
    const double r2 = r.squaredNorm();
    if (!std::isfinite(r2)) return -1;
    if (r2 <= target2) return 2 * it;
    if (omega == 0) return -1;
  }
  return -1;
}

}  // namespace pfsi::fluid
