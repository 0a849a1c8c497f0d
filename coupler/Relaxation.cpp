#include "coupler/Relaxation.hpp"

#include "common/Error.hpp"

namespace pfsi::coupler {

Eigen::VectorXd ExplicitCoupling::update(const Eigen::VectorXd&, const Eigen::VectorXd& xTilde) { return xTilde; }

Eigen::VectorXd ConstantRelaxation::update(const Eigen::VectorXd& x, const Eigen::VectorXd& xTilde) {
  PFSI_REQUIRE_EQUAL(x.size(), xTilde.size());
  return x + m_omega * (xTilde - x);
}

}  // namespace pfsi::coupler
