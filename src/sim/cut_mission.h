// The cut mission's sequencer (mission.type: cut): hover at the stand-off, spin the saw up, advance
// at the approach speed on the ducts with the attitude held level, cut, back off, hover.
//
// It sees what the flight computer would: position readings, the saw's speed, the lagged contact
// sensor and the saw controller's separation / jam flags. During the advance and the cut the ducts
// carry the feed (a feed-forward thrust plus a PID on the along-track position), so the airframe
// need not pitch to push: a tilt of the blade plane in the kerf is what binds the saw.
#pragma once

#include "sim/config.h"
#include "sim/cut_scene.h"

#include <Eigen/Core>

namespace skyprune::sim {

class CutMission {
 public:
  enum class Phase { Settle, SpinUp, Advance, Cut, BackOff, Hover };
  static const char* name(Phase p);

  struct Input {
    double t_s;
    Eigen::Vector3d p_W_m, v_W_mps;  ///< position readings
    double blade_speed_radps;
    bool contact_sensed;             ///< the contact sensor, after its lag
    bool separated;                  ///< the branch came off
    bool failed;                     ///< the saw controller reports a jam or stall
  };
  struct Output {
    Phase phase;
    bool saw_on;
    bool hold_pitch_level;           ///< advance and cut: pitch reference 0, ducts feed
    Eigen::Vector3d p_ref_W_m, v_ref_W_mps;
    double duct_feed_N;
    bool missed;                     ///< advanced past the branch without touching it
  };

  CutMission(const Scenario& s, const CutGeometry& g, double no_load_speed_radps);
  Output update(const Input& in, double dt_s);
  Phase phase() const { return phase_; }

 private:
  void enter(Phase p, double t_s, const Eigen::Vector3d& p_W_m);

  MissionConfig m_;
  double mass_kg_;
  double no_load_speed_radps_;
  double max_feed_N_;
  double advance_limit_m_;   ///< along-track distance after which the advance has missed
  double advance_timeout_s_; ///< or time (blocked by the tree, say)
  Eigen::Vector3d hold_W_m_;
  Phase phase_ = Phase::Settle;
  double phase_start_s_ = 0.0;
  double x_start_m_ = 0.0;   ///< along-track position where the current ramp started
  double advance_start_s_ = 0.0;
  double feed_integral_ = 0.0;
  bool missed_ = false;
};

}  // namespace skyprune::sim
