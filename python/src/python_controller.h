// An attitude law written in Python: any object with update(obs) -> 3 body torques (N m), and
// optionally reset(obs) and uses_observer, flown by the flight stack like a built-in law.
//
// update() is called at controller.rate_hz with the GIL taken for the call only (the simulation
// releases it while it steps). obs is one Observation object per controller whose arrays are
// updated in place every tick: cheap, but valid only during the call (copy what you keep).
//
// A Python exception ends the run as controller_error with the formatted traceback as its reason
// (the flight stack turns the std::exception thrown here into the exit status); so does a return
// that is not three finite numbers. KeyboardInterrupt and SystemExit end the run the same way and
// are raised again in Python once the simulation has stopped stepping (takeInterrupt()).
#pragma once

#include "control/attitude_controller.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <optional>
#include <string>

namespace skyprune::sim {
class Simulation;
}

namespace skyprune::python {

/// The values behind an Observation's arrays, owned by a capsule that every array holds.
struct ObservationBuffers {
  double q_wxyz[4];
  double attitude_rad[3], gyro_B_radps[3], rate_radps[3];
  double reference_rad[3], reference_rate_radps[3], reference_accel_radps2[3];
  double inertia_kgm2[9], principal_inertia_kgm2[3];
  double torque_limit_Nm[3], torque_centre_Nm[3];
  double applied_torque_B_Nm[3], unallocated_torque_B_Nm[3];
  double eso_rate_radps[3], eso_disturbance_radps2[3];
};

/// What a Python controller sees each control tick (skyprune.Observation): the fields of
/// control::AttitudeObservation as numpy arrays (read-only views, float64), and the cut's state.
class Observation {
 public:
  Observation();  ///< needs the GIL: makes the arrays
  /// Copies this tick's values into the arrays; sim gives the cut's state (may be null).
  void fill(const control::AttitudeObservation& obs, const sim::Simulation* sim);

  double t_s = 0.0;
  double dt_s = 0.0;
  bool contact_sensed = false;
  double contact_weight = 0.0;
  // The cut (zeros outside a cut mission): Bullet's blade-branch contact, the depth and the
  // branch diameter in the blade plane (m), the blade speed (rad/s), the mission phase (-1: none).
  bool saw_contact = false;
  double cut_depth_m = 0.0;
  double cut_diameter_m = 0.0;
  double blade_speed_radps = 0.0;
  int cut_phase = -1;

  pybind11::array q_wxyz, attitude_rad, gyro_B_radps, rate_radps;
  pybind11::array reference_rad, reference_rate_radps, reference_accel_radps2;
  pybind11::array inertia_kgm2, principal_inertia_kgm2;  ///< (3, 3) diagonal, and its diagonal (3,)
  pybind11::array torque_limit_Nm, torque_centre_Nm, applied_torque_B_Nm, unallocated_torque_B_Nm;
  pybind11::array eso_rate_radps, eso_disturbance_radps2;

 private:
  ObservationBuffers* buf_;
};

class PythonController final : public control::AttitudeController {
 public:
  /// controller: an object with update(obs), or a callable. Needs the GIL; throws
  /// pybind11::type_error when there is nothing to call.
  explicit PythonController(pybind11::object controller);
  ~PythonController() override;

  void reset(const control::AttitudeObservation& obs) override;
  Eigen::Vector3d update(const control::AttitudeObservation& obs) override;
  bool usesObserver() const override { return uses_observer_; }
  const char* name() const override { return "python"; }

  /// The simulation whose cut the observation reports (set once it exists).
  void attach(const sim::Simulation* sim) { sim_ = sim; }
  const pybind11::object& object() const { return object_; }
  /// A KeyboardInterrupt or SystemExit raised in the controller since the last call (needs the GIL).
  std::optional<pybind11::error_already_set> takeInterrupt();

 private:
  [[noreturn]] void fail(const char* method);

  pybind11::object object_, update_, reset_;
  pybind11::object observation_object_;
  Observation* observation_;  ///< owned by observation_object_
  bool uses_observer_ = false;
  const sim::Simulation* sim_ = nullptr;
  std::optional<pybind11::error_already_set> interrupt_;
};

/// Turns a Python value into three finite torques; throws std::runtime_error saying what was wrong
/// (None, a scalar, a wrong shape, a non-number, a non-finite value), as "<verb> a scalar: ...".
Eigen::Vector3d torqueFromPython(pybind11::handle value, const char* verb);

/// The exception being handled, formatted as Python prints it (traceback included).
std::string formatPythonError(const pybind11::error_already_set& e);

}  // namespace skyprune::python
