#include "sim/job_mission.h"

#include "sim/flight_setup.h"
#include "sim/robot_geometry.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace skyprune::sim {

namespace {
/// Arrived at a route's end: within this distance (m) and below this speed (m/s).
constexpr double kArrive_m = 0.10;
constexpr double kArriveSpeed_mps = 0.10;
/// Transit: speeding up and braking at this rate (m/s^2), so the robot stops at a stand-off a few
/// centimetres from the bark without running on into it.
constexpr double kTransitAccel_mps2 = 0.2;
/// The creep from the approach point to the stand-off.
constexpr double kCreepSpeed_mps = 0.08;
constexpr double kCreepAccel_mps2 = 0.08;
/// The battery check's estimate: the hover power times the time, by this factor for what hovering
/// leaves out (manoeuvres, the ducts, a gust), and this much time per arrival (settling within
/// kArrive_m and kArriveSpeed_mps).
constexpr double kEstimateFactor = 1.25;
constexpr double kArrivalAllowance_s = 1.5;

/// The time a trapezoidal profile (accelerate at a to v, cruise, brake) takes over length_m.
double trapezoidTime_s(double length_m, double speed_mps, double accel_mps2) {
  if (length_m <= 0.0) return 0.0;
  if (length_m < speed_mps * speed_mps / accel_mps2) return 2.0 * std::sqrt(length_m / accel_mps2);
  return length_m / speed_mps + speed_mps / accel_mps2;
}
}  // namespace

const char* JobMission::name(Phase p) {
  switch (p) {
    case Phase::Transit: return "transit";
    case Phase::Settle: return "settle";
    case Phase::SpinUp: return "spin_up";
    case Phase::Advance: return "advance";
    case Phase::Cut: return "cut";
    case Phase::BackOff: return "back_off";
    case Phase::Return: return "return";
    case Phase::Hover: return "hover";
  }
  return "?";
}

JobMission::JobMission(const Scenario& s, const JobGeometry& g, double no_load_speed_radps, JobPlan plan)
    : s_(s), g_(g), no_load_speed_radps_(no_load_speed_radps), start_W_m_(s.initial.position_m),
      start_yaw_rad_(s.initial.yaw_rad), hold_W_m_(s.initial.position_m), yaw_hold_rad_(s.initial.yaw_rad),
      plan_(std::move(plan)), route_world_(g.route_world) {
  if (!plan_.targets) {
    for (std::size_t i = 0; i < g.targets.size(); ++i) remaining_.push_back(static_cast<int>(i));
  } else {
    remaining_ = *plan_.targets;  // targets are in tree.branches order: an index is its branch
  }
  planned_ = remaining_;
  // Hovering, as the flight computer knows the robot: each of N rotors at sqrt(m g / N k_f).
  hover_W_ = hoverShaftPower_W(s.robot.rotors, nominalBody(s).mass_kg, s.physics.gravity_mps2) /
                 s.robot.power.motor_esc_efficiency +
             s.robot.power.avionics_W;
  next(0.0, start_W_m_, -1);
}

double JobMission::routeSpeed_mps(const Route& r, double yaw_delta_rad, bool creep) const {
  double v_mps = creep ? kCreepSpeed_mps : s_.mission.transit_speed_mps;
  const double turn_m = r.turn_m ? r.turn_m->second - r.turn_m->first : r.length_m;
  if (std::abs(yaw_delta_rad) > 1e-9 && turn_m > 0.0) {
    v_mps = std::min(v_mps, turn_m * s_.mission.transit_yaw_rate_radps / std::abs(yaw_delta_rad));
  }
  return v_mps;
}

Route JobMission::routeBetween(const Eigen::Vector3d& from, int from_owner, const Eigen::Vector3d& to, int to_owner) const {
  const JobTarget* out_of = from_owner >= 0 ? &g_.targets[static_cast<std::size_t>(from_owner)] : nullptr;
  const JobTarget* in_to = to_owner >= 0 ? &g_.targets[static_cast<std::size_t>(to_owner)] : nullptr;
  if (out_of != nullptr && !out_of->entry_W_m) out_of = nullptr;
  if (in_to != nullptr && !in_to->entry_W_m) in_to = nullptr;
  if (out_of == nullptr && in_to == nullptr) return planRoute(route_world_, from, to, from_owner, to_owner);
  // Out: back along the heading it came in on (clear on the way in; the tree has only lost wood).
  Route r;
  r.points_W_m.push_back(from);
  if (out_of != nullptr) {
    r.points_W_m.push_back(out_of->approach_W_m);
    r.points_W_m.push_back(*out_of->entry_W_m);
  }
  const Eigen::Vector3d ring_from = r.points_W_m.back();
  const Eigen::Vector3d ring_to = in_to != nullptr ? *in_to->entry_W_m : to;
  const Route ring = planRoute(route_world_, ring_from, ring_to, from_owner, to_owner);
  if (!ring.clear) return Route{};
  double out_m = 0.0;
  for (std::size_t i = 1; i < r.points_W_m.size(); ++i) out_m += (r.points_W_m[i] - r.points_W_m[i - 1]).norm();
  for (std::size_t i = 1; i < ring.points_W_m.size(); ++i) r.points_W_m.push_back(ring.points_W_m[i]);
  double in_m = 0.0;
  if (in_to != nullptr) {
    if (!hullPathClear(route_world_, g_.hull, approachPath(*in_to), in_to->yaw_rad, to_owner, kHullMargin_m)) {
      return Route{};
    }
    in_m = (in_to->approach_W_m - *in_to->entry_W_m).norm();
    r.points_W_m.push_back(in_to->approach_W_m);
  }
  r.length_m = out_m + ring.length_m + in_m;
  r.turn_m = std::make_pair(out_m, out_m + ring.length_m);
  r.clear = true;
  return r;
}

double JobMission::targetEstimate_Wh(const Route& to, int c) const {
  const JobTarget& t = g_.targets[static_cast<std::size_t>(c)];
  const MissionConfig& m = s_.mission;
  // There: the transit, the creep to the stand-off, and settling at both ends.
  const double turn_rad = std::remainder(t.yaw_rad - yaw_hold_rad_, 2.0 * M_PI);
  double time_s = trapezoidTime_s(to.length_m, routeSpeed_mps(to, turn_rad, false), kTransitAccel_mps2) +
                  trapezoidTime_s((t.standoff_W_m - t.approach_W_m).norm(), kCreepSpeed_mps, kCreepAccel_mps2) +
                  2.0 * kArrivalAllowance_s;
  // The cut: settle, spin up, advance the stand-off and through the branch, back off.
  const double cut_s = m.approach_speed_mps > 0.0 ? (m.standoff_m + t.local.branch.diameter_m) / m.approach_speed_mps : 0.0;
  const double saw_s = m.spin_up_s + cut_s;
  time_s += m.settle_s + saw_s + m.back_off_distance_m / m.back_off_speed_mps;
  // Home from the stand-off, when the job flies home.
  if (m.return_to_start) {
    const Route home = routeBetween(t.standoff_W_m, c, start_W_m_, -1);
    const double home_turn_rad = std::remainder(start_yaw_rad_ - t.yaw_rad, 2.0 * M_PI);
    if (home.clear) time_s += trapezoidTime_s(home.length_m, routeSpeed_mps(home, home_turn_rad, false), kTransitAccel_mps2);
  }
  // The saw at its current limit while it runs.
  const cutting::SawMotorConfig& motor = s_.robot.saw().motor;
  const double saw_W = motor.supply_V * motor.current_limit_A / s_.robot.power.motor_esc_efficiency;
  return (kEstimateFactor * hover_W_ * time_s + saw_W * saw_s) / 3600.0;
}

void JobMission::beginTransit(double t_s, const Route& r, double yaw_to_rad, bool creep) {
  route_ = r;
  if (!creep) {
    routes_.push_back(r);
    route_sorties_.push_back(sortie_);
  }
  creeping_ = creep;
  route_start_s_ = t_s;
  route_accel_mps2_ = creep ? kCreepAccel_mps2 : kTransitAccel_mps2;
  yaw_from_rad_ = yaw_hold_rad_;
  yaw_delta_rad_ = std::remainder(yaw_to_rad - yaw_hold_rad_, 2.0 * M_PI);
  // Slow enough that the turn to face the target keeps within the yaw rate.
  route_speed_mps_ = routeSpeed_mps(r, yaw_delta_rad_, creep);
}

void JobMission::next(double t_s, const Eigen::Vector3d& from, int from_owner) {
  while (!remaining_.empty()) {
    // The candidates: the next as listed, or every remaining one (nearest by route).
    std::vector<int> candidates =
        s_.mission.order == TargetOrder::Given ? std::vector<int>{remaining_.front()} : remaining_;
    int chosen = -1;
    Route best;
    for (int c : candidates) {
      const Route r = routeBetween(from, from_owner, g_.targets[static_cast<std::size_t>(c)].approach_W_m, c);
      if (r.clear && (!best.clear || r.length_m < best.length_m - 1e-9)) {
        best = r;
        chosen = c;
      }
    }
    if (chosen < 0 && plan_.reroute_after_cuts && candidates.size() == 1 && remaining_.size() > 1 &&
        std::find(deferred_.begin(), deferred_.end(), candidates.front()) == deferred_.end()) {
      // Not reachable yet: after the others, whose cuts may open the way.
      deferred_.push_back(candidates.front());
      remaining_.erase(remaining_.begin());
      remaining_.push_back(candidates.front());
      continue;
    }
    if (chosen < 0) {
      // None of the candidates is reachable: the first of them is skipped (nearest: all of them).
      for (int c : candidates) {
        Visit v;
        v.branch = g_.targets[static_cast<std::size_t>(c)].branch;
        v.no_route = true;
        visits_.push_back(v);
        remaining_.erase(std::find(remaining_.begin(), remaining_.end(), c));
      }
      continue;
    }
    const double estimate_Wh = targetEstimate_Wh(best, chosen);
    const double reserve = s_.mission.battery_reserve_fraction;
    if (reserve >= 0.0 && energy_Wh_ - battery_start_Wh_ + estimate_Wh > (1.0 - reserve) * s_.robot.power.battery_capacity_Wh) {
      if (!fresh_battery_ && sortie_ <= plan_.battery_swaps) {
        // A fresh battery would take it: home first (the target stays next in line).
        const Route home = routeBetween(from, from_owner, start_W_m_, -1);
        if (home.clear) {
          current_ = -1;
          swap_pending_ = true;
          stage_ = Stage::Return;
          beginTransit(t_s, home, start_yaw_rad_);
          return;
        }
      }
      if (fresh_battery_ && plan_.battery_swaps > 0) {
        // Not even a fresh battery takes it: this one is skipped, the others may fit.
        Visit v;
        v.branch = g_.targets[static_cast<std::size_t>(chosen)].branch;
        v.battery_reserve = true;
        v.estimate_Wh = estimate_Wh;
        v.sortie = sortie_;
        visits_.push_back(v);
        remaining_.erase(std::find(remaining_.begin(), remaining_.end(), chosen));
        continue;
      }
      // Not enough left to take it and come home with the reserve: this and the rest are skipped.
      for (int c : remaining_) {
        Visit v;
        v.branch = g_.targets[static_cast<std::size_t>(c)].branch;
        v.battery_reserve = true;
        if (c == chosen) v.estimate_Wh = estimate_Wh;
        visits_.push_back(v);
      }
      remaining_.clear();
      break;
    }
    remaining_.erase(std::find(remaining_.begin(), remaining_.end(), chosen));
    current_ = chosen;
    fresh_battery_ = false;
    Visit v;
    v.branch = g_.targets[static_cast<std::size_t>(chosen)].branch;
    v.sortie = sortie_;
    v.estimate_Wh = estimate_Wh;
    v.transit_start_s = t_s;
    v.route_length_m = best.length_m;
    visits_.push_back(v);
    stage_ = Stage::Transit;
    beginTransit(t_s, best, g_.targets[static_cast<std::size_t>(chosen)].yaw_rad);
    return;
  }
  current_ = -1;
  const Route home = routeBetween(from, from_owner, start_W_m_, -1);
  if (s_.mission.return_to_start && home.clear) {
    stage_ = Stage::Return;
    beginTransit(t_s, home, start_yaw_rad_);
  } else {
    stage_ = Stage::Done;
    finished_s_ = t_s;
  }
}

JobMission::Output JobMission::update(const Input& in, double dt_s) {
  energy_Wh_ = in.energy_Wh;
  Output out{};
  out.target = current_ >= 0 ? g_.targets[static_cast<std::size_t>(current_)].branch : -1;
  out.p_ref_W_m = hold_W_m_;
  out.v_ref_W_mps.setZero();
  out.yaw_rad = yaw_hold_rad_;
  out.phase = Phase::Hover;

  switch (stage_) {
    case Stage::Transit:
    case Stage::Return: flyRoute(in, out); break;
    case Stage::Swap: swapBattery(in); break;
    case Stage::Cutting: flyCut(in, dt_s, out); break;
    case Stage::Done: break;  // hover where the job ended
  }
  return out;
}

void JobMission::flyRoute(const Input& in, Output& out) {
  const auto [s_m, v_mps] = trapezoid(route_.length_m, route_speed_mps_, route_accel_mps2_, in.t_s - route_start_s_);
  const RoutePoint rp = pointAlong(route_, s_m, v_mps);
  out.p_ref_W_m = rp.p_W_m;
  out.v_ref_W_mps = rp.v_W_mps;
  const bool moving = s_m < route_.length_m;
  if (route_.turn_m) {
    // Turning on the ring's part of the route only, the heading held on the way out and in.
    const auto [a_m, b_m] = *route_.turn_m;
    const double f = b_m - a_m > 1e-9 ? std::clamp((s_m - a_m) / (b_m - a_m), 0.0, 1.0) : (s_m >= a_m ? 1.0 : 0.0);
    const bool turning = moving && s_m > a_m && s_m < b_m;
    out.yaw_rad = yaw_from_rad_ + yaw_delta_rad_ * (moving ? f : 1.0);
    out.yaw_rate_radps = turning && b_m - a_m > 1e-9 ? yaw_delta_rad_ * v_mps / (b_m - a_m) : 0.0;
  } else {
    out.yaw_rad = yaw_from_rad_ + yaw_delta_rad_ * (moving ? rp.fraction : 1.0);
    out.yaw_rate_radps = moving && route_.length_m > 0.0 ? yaw_delta_rad_ * v_mps / route_.length_m : 0.0;
  }
  out.phase = stage_ == Stage::Transit ? Phase::Transit : Phase::Return;
  hold_W_m_ = out.p_ref_W_m;
  yaw_hold_rad_ = out.yaw_rad;
  const bool arrived = !moving && (in.p_W_m - route_.points_W_m.back()).norm() < kArrive_m &&
                       in.v_W_mps.norm() < kArriveSpeed_mps;
  if (arrived && stage_ == Stage::Transit && !creeping_) {
    // At the approach point: creep the last stretch to the stand-off, facing the trunk.
    const JobTarget& t = g_.targets[static_cast<std::size_t>(current_)];
    Route creep;
    creep.clear = true;
    creep.points_W_m = {route_.points_W_m.back(), t.standoff_W_m};
    creep.length_m = (t.standoff_W_m - route_.points_W_m.back()).norm();
    beginTransit(in.t_s, creep, t.yaw_rad, true);
  } else if (arrived && stage_ == Stage::Transit) {
    const JobTarget& t = g_.targets[static_cast<std::size_t>(current_)];
    visits_.back().arrive_s = in.t_s;
    cut_.emplace(t.local, t.geometry_T, no_load_speed_radps_);
    cut_start_s_ = in.t_s;
    stage_ = Stage::Cutting;
  } else if (arrived && swap_pending_) {
    // Home for a fresh battery: the swap takes swap_time_s at the start point.
    swap_pending_ = false;
    stage_ = Stage::Swap;
    swap_start_s_ = in.t_s;
  } else if (arrived) {
    stage_ = Stage::Done;
    finished_s_ = in.t_s;
  }
}

void JobMission::swapBattery(const Input& in) {
  // The swap is flown as a hover at the start point (a landing is not modelled): what it draws
  // counts in the job's energy but against neither battery.
  battery_start_Wh_ = in.energy_Wh;
  if (in.t_s - swap_start_s_ >= plan_.swap_time_s) {
    ++sortie_;
    fresh_battery_ = true;
    next(in.t_s, hold_W_m_, -1);
  }
}

void JobMission::flyCut(const Input& in, double dt_s, Output& out) {
  const JobTarget& t = g_.targets[static_cast<std::size_t>(current_)];
  const Eigen::Matrix3d R_TW = t.R_WT.transpose();
  // The cut's sequencer runs in the target's frame, on its own clock from the arrival.
  const CutMission::Output c =
      cut_->update({in.t_s - cut_start_s_, R_TW * in.p_W_m, R_TW * in.v_W_mps, R_TW * in.a_W_mps2,
                    in.blade_speed_radps, in.motor_current_A, in.pitch_ref_rad, in.pitch_rad, in.contact_sensed,
                    in.separated,
                    in.failed},
                   dt_s);
  out.p_ref_W_m = t.R_WT * c.p_ref_W_m;
  out.v_ref_W_mps = t.R_WT * c.v_ref_W_mps;
  out.saw_on = c.saw_on;
  out.hold_pitch_level = c.hold_pitch_level;
  out.duct_feed_N = c.duct_feed_N;
  out.feed_pitch_rad = c.feed_pitch_rad;
  out.missed = c.missed;
  out.yaw_rad = t.yaw_rad;
  yaw_hold_rad_ = t.yaw_rad;
  hold_W_m_ = out.p_ref_W_m;
  switch (c.phase) {
    case CutMission::Phase::Settle: out.phase = Phase::Settle; break;
    case CutMission::Phase::SpinUp: out.phase = Phase::SpinUp; break;
    case CutMission::Phase::Advance: out.phase = Phase::Advance; break;
    case CutMission::Phase::Cut: out.phase = Phase::Cut; break;
    case CutMission::Phase::BackOff: out.phase = Phase::BackOff; break;
    case CutMission::Phase::Hover: out.phase = Phase::BackOff; break;
  }
  if (c.phase == CutMission::Phase::Hover) {
    // Backed off: this target is done, on to the next.
    visits_.back().end_s = in.t_s;
    if (plan_.reroute_after_cuts && in.separated) {
      // The branch is a stump now: the transit keeps clear of what is left of it (the first
      // obstacle of its own is the branch, base to tip: jobGeometry's order).
      for (Obstacle& o : route_world_.obstacles) {
        if (o.owner == t.branch) {
          o.b_W_m = t.cut_point_W_m;
          break;
        }
      }
    }
    cut_.reset();
    next(in.t_s, hold_W_m_, t.branch);
  }
}

}  // namespace skyprune::sim
