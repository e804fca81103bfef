// Saw motor and blade: a BLDC on a fixed supply, modelled as a DC machine (docs/model.md §8).
//
//   V = R i + K_e omega,  i clamped to [-I_max, I_max] (the ESC's current limit),
//   tau_m = K_t i,  K_t = K_e = 60 / (2 pi Kv)  (SI, N m/A = V s/rad),
//   J omega_dot = tau_m - c omega - tau_resist,  tau_resist = coulomb + load + brake.
// The resisting torques (bearing friction, the cut's Fx R, jam friction) only oppose motion: they
// slow the blade to a stop and then hold it, never spin it backwards; a stopped blade restarts only
// when the drive torque at zero speed exceeds them. Nothing else drives the blade backwards, so
// omega >= 0 always. Above V / K_e the current turns negative (regenerative braking, same limit).
//
// Time stepping is backward Euler on the piecewise-linear drive torque (three pieces: current at +I_max,
// unsaturated, at -I_max), solved in closed form: unconditionally stable and monotone, first-order
// accurate; at dt = 1 ms the unsaturated electrical-mechanical time constant J R / (K_t K_e) ~ 46 ms
// is resolved with ~dt/tau ~ 2 % error per step in a transient. Resisting torques are held over the step.
#pragma once

#include "common/config_fields.h"

namespace skyprune::cutting {

struct SawMotorConfig {
  double supply_V = 22.2;         // 6S pack, V, > 0
  double kv_rpm_per_V = 400.0;    // motor velocity constant, rpm/V, > 0
  double resistance_ohm = 0.04;   // winding + ESC resistance, ohm, > 0
  double current_limit_A = 30.0;  // I_max, A, > 0 (30 A ~ 0.63 kW at the limit speed)
  double inertia_kgm2 = 6.5e-4;   // blade + rotor about the spin axis, kg m^2, > 0
  double viscous_Nmspr = 1e-5;    // viscous drag c, N m s/rad, >= 0
  double coulomb_Nm = 0.02;       // bearing / seal friction, N m, >= 0
  double stall_fraction = 0.25;   // omega below this fraction of the no-load speed = stalled, (0, 1)
  /// Scenario keys `robot.saw.*`.
  template <class V> void fields(V& v) {
    v.field("supply_V", supply_V, Range::positive());
    v.field("kv_rpm_per_V", kv_rpm_per_V, Range::positive());
    v.field("resistance_ohm", resistance_ohm, Range::positive());
    v.field("current_limit_A", current_limit_A, Range::positive());
    v.field("inertia_kgm2", inertia_kgm2, Range::positive());
    v.field("coulomb_Nm", coulomb_Nm, Range::nonNegative());
    v.field("viscous_Nmspr", viscous_Nmspr, Range::nonNegative());
    v.field("stall_fraction", stall_fraction, Range{0.0, 1.0, true, true});
  }
  void validate() const { checkFields(*this, "saw"); }  ///< throws std::invalid_argument naming the key
  double torqueConstant_NmpA() const;  // K_t = K_e = 60 / (2 pi Kv)
  double noLoadSpeed_radps() const;    // ideal no-load speed V / K_e (friction not subtracted)
};

class SawMotor {
 public:
  struct Input {
    bool enabled;    // ESC driving at full supply; false: open circuit, the blade coasts
    double load_Nm;  // cutting load Fx R, >= 0, opposes the spin
    double brake_Nm; // jam friction (binding, pinch), >= 0, opposes the spin
  };
  struct Output {
    double speed_radps;           // blade speed at the end of the step, >= 0
    double current_A;             // motor current over the step (0 when disabled)
    double motor_torque_Nm;       // electromagnetic torque on the rotor, K_t i
    double reaction_on_mount_Nm;  // torque on the airframe about the blade axis, -motor_torque_Nm
    bool stalled;                 // enabled and speed < stall_fraction * noLoadSpeed_radps()
                                  // (also true while spinning up: read it during a cut)
  };

  // Throws std::invalid_argument if the config is invalid. Starts at rest.
  explicit SawMotor(const SawMotorConfig& config);

  void reset(double speed_radps = 0.0);  // precondition speed >= 0 (assert)

  // One step of dt_s (> 0). Preconditions (assert): load_Nm >= 0, brake_Nm >= 0.
  Output update(const Input& in, double dt_s);

  double speed_radps() const { return omega_; }
  double kineticEnergy_J() const;  // 0.5 J omega^2 (~280 J at no-load for the defaults)
  const SawMotorConfig& config() const { return config_; }

  // Drive torque at speed omega (enabled), N m: K_t clamp((V - K_e omega) / R, -I_max, I_max).
  double driveTorque_Nm(double speed_radps) const;

 private:
  SawMotorConfig config_;
  double k_;  // K_t = K_e
  double omega_ = 0.0;
};

}  // namespace skyprune::cutting
