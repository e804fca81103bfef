// The three attitude laws the project ships, behind the AttitudeController interface
// (control/attitude_controller.h): the source paper's NFTSM fed by the ESO, and the two baselines it
// is judged against, a linear MPC and PX4's cascaded attitude P / rate PID. None of them sees the
// truth; each reads the AttitudeObservation the flight stack assembles.
#pragma once

#include "control/attitude_controller.h"
#include "control/mpc.h"
#include "control/nftsm.h"
#include "control/px4_pid.h"

#include <array>
#include <vector>

namespace skyprune::control {

/// NFTSM per axis (docs/model.md section 5) with the ESO's z3 as its disturbance feed-forward.
class NftsmAttitudeController final : public AttitudeController {
 public:
  explicit NftsmAttitudeController(const NftsmConfig& config);
  void reset(const AttitudeObservation&) override {}
  Eigen::Vector3d update(const AttitudeObservation& obs) override;
  bool usesObserver() const override { return true; }
  const char* name() const override { return "nftsm"; }

 private:
  std::array<NftsmAxis, 3> axes_;
};

/// Linear MPC per axis on the double integrator J theta_dd = u (docs/model.md section 6).
class MpcAttitudeController final : public AttitudeController {
 public:
  /// inertia and limits per axis from the context; the horizon's step is the control period.
  MpcAttitudeController(const MpcConfig& config, const ControllerContext& context);
  void reset(const AttitudeObservation&) override;
  Eigen::Vector3d update(const AttitudeObservation& obs) override;
  const char* name() const override { return "mpc"; }

 private:
  std::vector<MpcAxis> axes_;
};

/// PX4's quaternion attitude P and body-rate PID (docs/model.md section 6).
class PidAttitudeController final : public AttitudeController {
 public:
  PidAttitudeController(const Px4PidConfig& config, const ControllerContext& context);
  void reset(const AttitudeObservation&) override { rate_.reset(); }
  Eigen::Vector3d update(const AttitudeObservation& obs) override;
  const char* name() const override { return "pid"; }

 private:
  Px4AttitudeP attitude_;
  Px4RatePid rate_;
};

}  // namespace skyprune::control
