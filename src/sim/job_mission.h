// The pruning job's sequencer (mission.type: pruning_job): for each target in turn, a transit
// flight clear of the tree and the power line's clearance (ducts off, saw off), then the single
// cut's sequence (sim/cut_mission.h: stand-off hover, spin-up, advance, cut, back off) run in the
// target's frame; a target whose cut fails is logged and the job goes on; a target no clear route
// reaches is skipped. After the last target the robot flies back to where it started.
//
// Like the cut's sequencer it sees what the flight computer would: position and accelerometer
// readings, the saw's speed and current, the lagged contact sensor and the saw controller's
// separation and jam flags.
#pragma once

#include "sim/cut_mission.h"
#include "sim/job_route.h"
#include "sim/job_scene.h"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace skyprune::sim {

/// What a job flies beyond the scenario's keys (a mission that builds on the job sets it): which
/// targets in which order, and fresh batteries at the start point.
struct JobPlan {
  /// Indices into tree.branches, flown in this order (with mission.order given); nullopt: every branch.
  std::optional<std::vector<int>> targets;
  /// When the battery check says the next target and the way home do not fit, fly home, take a
  /// fresh battery (this many times at most; swap_time_s hovering at the start) and go on.
  int battery_swaps = 0;
  double swap_time_s = 0.0;
  /// The transit's obstacles follow the cuts: a branch cut through is its stump from then on, and a
  /// target no clear route reaches waits until the others are taken before it is skipped (clearing
  /// from the outside in opens the way to the inner branches).
  bool reroute_after_cuts = false;
};

class JobMission {
 public:
  /// The job's phases (telemetry `phase`, and the buckets its energy is counted in).
  enum class Phase { Transit, Settle, SpinUp, Advance, Cut, BackOff, Return, Hover };
  static constexpr std::size_t kPhaseCount = 8;
  static const char* name(Phase p);

  struct Input {
    double t_s;
    Eigen::Vector3d p_W_m, v_W_mps;  ///< position readings
    Eigen::Vector3d a_W_mps2;        ///< accelerometer, turned into W by the attitude reading, gravity removed
    double blade_speed_radps;
    double motor_current_A;          ///< the saw's ESC
    double pitch_ref_rad;            ///< the pitch reference flown at the last tick
    double pitch_rad;                ///< the attitude reading's pitch
    bool contact_sensed, separated, failed;  ///< the active target's saw and cut
    double energy_Wh = 0.0;                  ///< drawn from the battery so far
  };
  struct Output {
    Phase phase;
    int target;                      ///< the branch (index in tree.branches) flown to or cut, -1 none
    bool saw_on, hold_pitch_level, missed;
    Eigen::Vector3d p_ref_W_m, v_ref_W_mps;
    double duct_feed_N;
    double feed_pitch_rad;           ///< with hold_pitch_level: the feed loop's pitch
    double yaw_rad, yaw_rate_radps;
  };
  /// One target as the job took it (in the order flown, then those never reached).
  struct Visit {
    int branch = -1;
    bool no_route = false;           ///< no clear route: skipped
    bool battery_reserve = false;    ///< skipped: the battery would not keep its reserve
    double estimate_Wh = 0.0;        ///< what the target and the flight home were estimated to take
    std::optional<double> transit_start_s, arrive_s, end_s;
    double route_length_m = 0.0;
    int sortie = 1;                  ///< the battery it was flown on (1: the first)
  };

  JobMission(const Scenario& s, const JobGeometry& g, double no_load_speed_radps, JobPlan plan = {});
  Output update(const Input& in, double dt_s);
  /// The job is over: every target taken or skipped, and back at the start (when asked).
  bool finished() const { return finished_s_.has_value(); }
  std::optional<double> finishedTime_s() const { return finished_s_; }
  const std::vector<Visit>& visits() const { return visits_; }
  /// The routes flown, in order (for the figure and the tests).
  const std::vector<Route>& routes() const { return routes_; }
  /// The sortie each route was flown in (1 first), parallel to routes().
  const std::vector<int>& routeSorties() const { return route_sorties_; }
  /// The targets the job was given (indices into tree.branches), in order.
  const std::vector<int>& plannedTargets() const { return planned_; }
  /// The energy drawn (Wh, of all batteries) when the battery in use was put in: 0 for the first.
  double batteryStart_Wh() const { return battery_start_Wh_; }
  /// Batteries used so far (1 + swaps).
  int batteriesUsed() const { return sortie_; }

 private:
  enum class Stage { Transit, Cutting, Return, Swap, Done };
  /// Plans the route to the next target from `from` (or back to the start); skips targets no clear
  /// route reaches.
  void next(double t_s, const Eigen::Vector3d& from, int from_owner);
  void beginTransit(double t_s, const Route& r, double yaw_to_rad, bool creep = false);
  /// update's stages: flying a route (transit or return) and what arriving starts; the battery
  /// swap at the start point; the cut of the current target, in its frame, and what its end starts.
  void flyRoute(const Input& in, Output& out);
  void swapBattery(const Input& in);
  void flyCut(const Input& in, double dt_s, Output& out);
  /// The route from `from` (near target from_owner's stand-off, or -1) to `to` (target to_owner's
  /// approach point, or -1: anywhere else): out the way from_owner was entered and in along
  /// to_owner's heading where they have an entry point (JobTarget::entry_W_m), the robot's hull
  /// clear of the tree on the way in, the ring's route between.
  Route routeBetween(const Eigen::Vector3d& from, int from_owner, const Eigen::Vector3d& to, int to_owner) const;
  /// The transit speed for a route that turns the robot by yaw_delta_rad on the way.
  double routeSpeed_mps(const Route& r, double yaw_delta_rad, bool creep) const;
  /// The energy, Wh, to fly `to` from where the robot is, cut target c and fly home from it.
  double targetEstimate_Wh(const Route& to, int c) const;

  const Scenario& s_;
  const JobGeometry& g_;
  double no_load_speed_radps_;
  Eigen::Vector3d start_W_m_;
  double start_yaw_rad_;
  std::vector<int> remaining_;  ///< branches not yet taken, in the given order
  std::vector<Visit> visits_;
  std::vector<Route> routes_;
  Stage stage_ = Stage::Transit;
  int current_ = -1;            ///< index into g_.targets of the target flown to or cut
  Route route_;
  double route_start_s_ = 0.0, route_speed_mps_ = 0.0, route_accel_mps2_ = 0.0;
  bool creeping_ = false;       ///< on the last, slow leg from the approach point to the stand-off
  double yaw_from_rad_ = 0.0, yaw_delta_rad_ = 0.0;
  std::optional<CutMission> cut_;
  double cut_start_s_ = 0.0;
  Eigen::Vector3d hold_W_m_;
  double yaw_hold_rad_ = 0.0;
  std::optional<double> finished_s_;
  double energy_Wh_ = 0.0;      ///< drawn so far, as the last update saw it
  double hover_W_ = 0.0;        ///< the electrical power of hovering, nominal
  JobPlan plan_;
  RouteWorld route_world_;      ///< g_.route_world, with the cut branches as stumps (reroute_after_cuts)
  std::vector<int> deferred_;   ///< targets put back once for want of a route
  std::vector<int> planned_;
  std::vector<int> route_sorties_;
  int sortie_ = 1;              ///< the battery in use (1: the first)
  bool swap_pending_ = false;   ///< flying home for a fresh battery
  bool fresh_battery_ = true;   ///< no target started on the battery in use yet
  double swap_start_s_ = 0.0;
  double battery_start_Wh_ = 0.0;
};

}  // namespace skyprune::sim
