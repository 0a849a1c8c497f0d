#pragma once
// Interface quasi-Newton with an inverse Jacobian from a least-squares model (IQN-ILS; Degroote, Bathe &
// Vierendeels 2009, Comput. Struct. 87:793-801).

#include <deque>

#include "coupler/Acceleration.hpp"

namespace pfsi::coupler {

/// Columns v_i = r_{i+1} − r_i (residual differences) and w_i = x̃_{i+1} − x̃_i (output differences), newest first;
/// c = argmin ‖V c + r_k‖ (QR of V with a filter), x_{k+1} = x̃_k + W c. With no column yet (first iteration of
/// the first step, or without reuse), constant relaxation x_{k+1} = x_k + ω0 r_k. Columns of the last `reuseSteps`
/// accepted steps are kept; the number of columns is capped at the interface size.
class IqnIls : public Acceleration {
 public:
  IqnIls(double omega0, double filter, int reuseSteps);
  std::string name() const override { return "iqn-ils"; }
  void beginStep() override;
  Eigen::VectorXd update(const Eigen::VectorXd& x, const Eigen::VectorXd& xTilde) override;
  void acceptStep() override;
  void rejectStep() override;
  double omega() const override { return m_omega; }
  void archive(Archive& a) override;
  /// Columns in use after the last update (after filtering).
  int columns() const { return static_cast<int>(m_columns.size()); }

 private:
  struct Column {
    Eigen::VectorXd v, w;
    int age = 0;  ///< accepted steps since the column was made (0: this step)
  };
  double m_omega0, m_filter;
  int m_reuseSteps;
  double m_omega;
  bool m_hasPrevious = false;
  Eigen::VectorXd m_previousResidual, m_previousOutput;
  std::deque<Column> m_columns;  ///< newest first
};

/// Result of the filtered QR least-squares solve.
struct FilteredLeastSquares {
  Eigen::VectorXd coefficients;  ///< c, one per kept column
  std::vector<int> kept;         ///< indices of the kept columns of V, in order
};

/// Solve min ‖V c + r‖ by modified Gram-Schmidt QR of V's columns taken in order (newest first); a column whose
/// part orthogonal to the kept ones satisfies ‖v_orth‖ < filter·‖v‖ is dropped (QR2 filter), and at most
/// V.rows() columns are kept. c = −R⁻¹ Qᵀ r.
FilteredLeastSquares filteredLeastSquares(const Eigen::MatrixXd& V, const Eigen::VectorXd& r, double filter);

}  // namespace pfsi::coupler
