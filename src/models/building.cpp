#include "shaketraj/models/building.hpp"

#include <Eigen/Dense>

namespace shaketraj {

std::array<std::complex<double>, 2> buildingFrequencyResponse(const BuildingParams& b, const SineForce& w) {
  using C = std::complex<double>;
  const double W = w.Omega;
  const Eigen::Matrix2cd Z = (b.stiffness() - W * W * b.mass()).cast<C>() + C(0.0, W) * b.damping().cast<C>();
  const Eigen::Vector2cd X = Z.partialPivLu().solve(Eigen::Vector2cd(C(0.0), C(w.w0)));
  return {X(0), X(1)};
}

}  // namespace shaketraj
