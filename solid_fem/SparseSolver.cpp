#include "solid_fem/SparseSolver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/UmfPackSupport>
#include <algorithm>
#include <cmath>

namespace pfsi::solid {

struct SparseSolver::Impl {
  Eigen::CholmodSimplicialLLT<SparseMatrix, Eigen::Lower> cholmod;
  Eigen::UmfPackLU<SparseMatrix> umfpack;
  bool cholmodAnalyzed = false;
  bool umfpackAnalyzed = false;
};

SparseSolver::SparseSolver() : m_impl(std::make_unique<Impl>()) {}
SparseSolver::~SparseSolver() = default;

void SparseSolver::reset() {
  m_impl = std::make_unique<Impl>();
  m_patternNonZeros = -1;
  m_transposeIndex.clear();
}

bool SparseSolver::isSymmetric(const SparseMatrix& a) {
  // One pass over the values with the transpose positions of the pattern (found once per pattern by a binary
  // search in each column: the inner indices are sorted).
  const int* outer = a.outerIndexPtr();
  const int* inner = a.innerIndexPtr();
  const double* values = a.valuePtr();
  if (static_cast<Eigen::Index>(m_transposeIndex.size()) != a.nonZeros()) {
    m_transposeIndex.assign(a.nonZeros(), -1);
    for (int j = 0; j < a.outerSize(); ++j)
      for (int k = outer[j]; k < outer[j + 1]; ++k) {
        const int i = inner[k];
        const int* first = inner + outer[i];
        const int* last = inner + outer[i + 1];
        const int* found = std::lower_bound(first, last, j);
        if (found != last && *found == j) m_transposeIndex[k] = static_cast<int>(found - inner);
      }
  }
  double scale = 0.0, difference = 0.0;
  for (Eigen::Index k = 0; k < a.nonZeros(); ++k) {
    scale = std::max(scale, std::abs(values[k]));
    const int t = m_transposeIndex[k];
    difference = std::max(difference, std::abs(values[k] - (t >= 0 ? values[t] : 0.0)));
  }
  return difference <= 1e-10 * scale;
}

bool SparseSolver::factorize(const SparseMatrix& a) {
  if (a.nonZeros() != m_patternNonZeros) {
    if (m_patternNonZeros >= 0) reset();
    m_patternNonZeros = a.nonZeros();
  }
  Impl& s = *m_impl;
  ++m_numericFactorizations;
  if (isSymmetric(a)) {
    if (!s.cholmodAnalyzed) {
      s.cholmod.analyzePattern(a);
      s.cholmodAnalyzed = true;
      ++m_symbolicAnalyses;
    }
    s.cholmod.factorize(a);
    if (s.cholmod.info() == Eigen::Success) {
      m_method = Method::Cholmod;
      return true;
    }
  }
  if (!s.umfpackAnalyzed) {
    s.umfpack.analyzePattern(a);
    s.umfpackAnalyzed = true;
    ++m_symbolicAnalyses;
  }
  s.umfpack.factorize(a);
  m_method = Method::Umfpack;
  return s.umfpack.info() == Eigen::Success;
}

Eigen::VectorXd SparseSolver::solve(const Eigen::VectorXd& b) const {
  return m_method == Method::Cholmod ? Eigen::VectorXd(m_impl->cholmod.solve(b))
                                     : Eigen::VectorXd(m_impl->umfpack.solve(b));
}

const char* toString(SparseSolver::Method m) { return m == SparseSolver::Method::Cholmod ? "cholmod" : "umfpack"; }

}  // namespace pfsi::solid
