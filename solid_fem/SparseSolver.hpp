#pragma once
// Sparse direct solves of the Newton systems with SuiteSparse through Eigen: CHOLMOD (simplicial LL^T) while
// the matrix is symmetric positive definite, UMFPACK (LU) otherwise. The symbolic analysis (ordering, elimination
// tree) is done once per sparsity pattern; every Newton iteration only refactorizes numerically.
// Simplicial, not supernodal, CHOLMOD: on the thin 2D meshes of the structure the supernodes are a few columns wide,
// and the supernodal numeric factorization of SuiteSparse 5 starts its 4 OpenMP threads (a compile-time constant,
// not OMP_NUM_THREADS) for them: in perf on the coupled steel panel 15 % of the solid's samples were in libgomp and
// 18 % in the kernel (futexes, IRQ paths); docs/performance.md "Structure".

#include <Eigen/SparseCore>
#include <memory>
#include <string>
#include <vector>

namespace pfsi::solid {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

class SparseSolver {
 public:
  enum class Method { Cholmod, Umfpack };
  SparseSolver();
  ~SparseSolver();
  SparseSolver(const SparseSolver&) = delete;
  SparseSolver& operator=(const SparseSolver&) = delete;

  /// Forget the symbolic analyses (call when the sparsity pattern changes).
  void reset();
  /// Numeric factorization of A (symbolic analysis on the first call for this pattern). CHOLMOD is tried when A
  /// is symmetric (|A - A^T|_max <= 1e-10 |A|_max); if CHOLMOD reports a non-positive pivot, UMFPACK is used.
  /// Returns false if both fail (singular matrix). The pattern of A must be the one of the first call since the
  /// last reset() (checked by the number of nonzeros: a different count resets).
  bool factorize(const SparseMatrix& a);
  /// x = A^{-1} b with the last factorization.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  Method lastMethod() const { return m_method; }
  /// Symbolic analyses (CHOLMOD and UMFPACK each count) and numeric factorizations since construction.
  int symbolicAnalyses() const { return m_symbolicAnalyses; }
  long numericFactorizations() const { return m_numericFactorizations; }

 private:
  bool isSymmetric(const SparseMatrix& a);

  struct Impl;
  std::unique_ptr<Impl> m_impl;
  Method m_method = Method::Cholmod;
  int m_symbolicAnalyses = 0;
  long m_numericFactorizations = 0;
  Eigen::Index m_patternNonZeros = -1;
  std::vector<int> m_transposeIndex;  ///< nonzero k = (i, j) -> nonzero of (j, i), or -1 if not stored
};

const char* toString(SparseSolver::Method m);

}  // namespace pfsi::solid
