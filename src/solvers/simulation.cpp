#include "shaketraj/solvers/simulation.hpp"

#include <sstream>
#include <stdexcept>
#include <string>

namespace shaketraj {

namespace {

// x' = f(t, x, u(t, x)) for the Integrator, with the closed-loop Jacobian.
class ClosedLoopRhs final : public OdeRhs {
 public:
  ClosedLoopRhs(DynamicsFunction& f, InputLaw& law)
      : f_(f),
        law_(law),
        u_(f.inputDimension()),
        fx_(f.stateDimension(), f.stateDimension()),
        fu_(f.stateDimension(), f.inputDimension()),
        dudx_(f.inputDimension(), f.stateDimension()),
        xdot_(f.stateDimension()) {}
  bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot) override {
    law_.evaluate(t, x, u_);
    f_.evaluate(t, x, u_, xdot);
    return xdot.allFinite();
  }
  bool jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) override {
    law_.evaluate(t, x, u_);
    f_.linearize(t, x, u_, xdot_, fx_, fu_);
    J = fx_;
    if (law_.stateJacobian(t, x, dudx_)) J.noalias() += fu_ * dudx_;
    return J.allFinite();
  }
  const Eigen::VectorXd& lastInput() const { return u_; }

 private:
  DynamicsFunction& f_;
  InputLaw& law_;
  Eigen::VectorXd u_;
  Eigen::MatrixXd fx_, fu_, dudx_;
  Eigen::VectorXd xdot_;
};

}  // namespace

SimulationResult simulate(DynamicsFunction& f, InputLaw& input, const Eigen::Ref<const Eigen::VectorXd>& x0, double t0,
                          double tf, const SimulationOptions& options) {
  const int nx = f.stateDimension(), nu = f.inputDimension();
  if (x0.size() != nx) throw std::invalid_argument("simulate: x0 has the wrong dimension");
  if (input.inputDimension() != nu) throw std::invalid_argument("simulate: input law and model disagree on nu");
  if (!(tf > t0)) throw std::invalid_argument("simulate: need tf > t0");
  ClosedLoopRhs rhs(f, input);
  Integrator integ(f.stateScale(), options.integrator);
  integ.reset(rhs, t0, x0);

  std::vector<double> times;
  std::vector<Eigen::VectorXd> inputs;
  SimulationResult out;
  out.trajectory.state = HermiteTrajectory(nx);
  Eigen::VectorXd x = x0, xdot(nx);
  auto record = [&](double t) {
    if (!rhs.rhs(t, x, xdot)) {
      std::ostringstream s;
      s << "simulate: f is not finite at the accepted step t = " << t << " s";
      throw IntegrationError(s.str(), t, 0);
    }
    out.trajectory.state.append(t, x, xdot);
    times.push_back(t);
    inputs.push_back(rhs.lastInput());
  };
  record(t0);
  double t = t0;
  try {
    while (t < tf) {
      t = integ.step(tf, x);
      record(t);
    }
  } catch (const IntegrationError& e) {
    throw IntegrationError(std::string("simulate: ") + e.what(), e.time(), e.flag());
  }
  Eigen::MatrixXd U(nu, static_cast<Eigen::Index>(inputs.size()));
  for (std::size_t k = 0; k < inputs.size(); ++k) U.col(static_cast<Eigen::Index>(k)) = inputs[k];
  out.trajectory.input = HermiteTrajectory::fromSamples(times, U);
  out.stats = integ.stats();
  return out;
}

}  // namespace shaketraj
