#include "residual_law.h"

#include <cassert>

namespace skyprune::python {

ResidualLaw::ResidualLaw(std::unique_ptr<control::AttitudeController> inner) : inner_(std::move(inner)) {
  assert(inner_);
  restart();
}

void ResidualLaw::restart() {
  residual_B_Nm_.setZero();
  last_ = control::AttitudeObservation{};
  last_.t_s = -1.0;
}

void ResidualLaw::reset(const control::AttitudeObservation& obs) {
  last_ = obs;
  inner_->reset(obs);
}

Eigen::Vector3d ResidualLaw::update(const control::AttitudeObservation& obs) {
  last_ = obs;
  return inner_->update(obs) + residual_B_Nm_;
}

}  // namespace skyprune::python
