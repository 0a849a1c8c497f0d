#pragma once
// The two simplest updates: explicit (one pass) and constant under-relaxation.

#include "coupler/Acceleration.hpp"

namespace pfsi::coupler {

/// Explicit (staggered, one pass per step) coupling: x_{k+1} = x̃_k, and the step is not iterated.
class ExplicitCoupling : public Acceleration {
 public:
  std::string name() const override { return "explicit"; }
  bool iterates() const override { return false; }
  void beginStep() override {}
  /// x_{k+1} = x̃_k.
  Eigen::VectorXd update(const Eigen::VectorXd& x, const Eigen::VectorXd& xTilde) override;
  double omega() const override { return 1.0; }
  void archive(Archive&) override {}  // stateless
};

/// Constant under-relaxation: x_{k+1} = x_k + ω (x̃_k − x_k).
class ConstantRelaxation : public Acceleration {
 public:
  explicit ConstantRelaxation(double omega) : m_omega(omega) {}
  void archive(Archive&) override {}  // stateless
  std::string name() const override { return "constant"; }
  void beginStep() override {}
  /// x_{k+1} = x_k + ω r_k with r_k = x̃_k − x_k.
  Eigen::VectorXd update(const Eigen::VectorXd& x, const Eigen::VectorXd& xTilde) override;
  double omega() const override { return m_omega; }

 private:
  double m_omega;
};

}  // namespace pfsi::coupler
