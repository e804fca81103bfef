// An attitude law plus a body torque the caller sets: tau = inner(obs) + residual, the residual held
// until it is set again. What a learned policy's action adds to the project's ESO-NFTSM in
// skyprune.env.CutEnv, with no Python call per control tick. The stack clamps the sum to its torque
// limits as it clamps any law's output.
#pragma once

#include "control/attitude_controller.h"

#include <memory>
#include <string>

namespace skyprune::python {

class ResidualLaw final : public control::AttitudeController {
 public:
  explicit ResidualLaw(std::unique_ptr<control::AttitudeController> inner);

  void reset(const control::AttitudeObservation& obs) override;
  Eigen::Vector3d update(const control::AttitudeObservation& obs) override;
  bool usesObserver() const override { return inner_->usesObserver(); }
  const char* name() const override { return inner_->name(); }

  /// Body torque added from the next control tick on, N m (finite).
  void setResidual(const Eigen::Vector3d& tau_B_Nm) { residual_B_Nm_ = tau_B_Nm; }
  const Eigen::Vector3d& residual() const { return residual_B_Nm_; }
  /// Back to the start of a run: no residual, nothing seen yet.
  void restart();
  /// A new inner law (the scenario's own, built anew when the simulation is reset).
  void replaceInner(std::unique_ptr<control::AttitudeController> inner) { inner_ = std::move(inner); }
  control::AttitudeController& inner() { return *inner_; }
  /// What the law saw at the last control tick (t_s < 0 before the first).
  const control::AttitudeObservation& lastObservation() const { return last_; }

 private:
  std::unique_ptr<control::AttitudeController> inner_;
  Eigen::Vector3d residual_B_Nm_ = Eigen::Vector3d::Zero();
  control::AttitudeObservation last_;
};

}  // namespace skyprune::python
