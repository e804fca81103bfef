// The video observer and the scene's render objects with their colours.
#include "assets/mesh.h"
#include "common/frames.h"
#include "sim/hud_text.h"
#include "sim/observers.h"
#include "sim/plant.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace skyprune::sim {

VideoObserver::VideoObserver(Simulation& sim, std::unique_ptr<render::FrameSink> sink, double fps,
                             std::function<void(const render::Snapshot&)> on_frame)
    : sink_(std::move(sink)),
      ticks_per_frame_(sim.scenario().physics.rate_hz / fps),
      fps_(fps),
      on_frame_(std::move(on_frame)),
      propeller_hub_B_m_(rotorPositions_B(sim.scenario().robot.rotors.rotors())) {
  for (const RotorSpec& r : sim.scenario().robot.rotors.rotors()) rotor_spin_.push_back(r.spinSign());
  rotor_angle_rad_.assign(rotor_spin_.size(), 0.0);
  for (const assets::MeshPart& part : assets::loadMeshFile(sim.airframeMeshPath())) {
    airframe_parts_.push_back(part.name);
    // A propeller turns about the centre of the airframe's disc part of its rotor ("rotor1".."rotorN").
    for (std::size_t i = 0; i < propeller_hub_B_m_.size(); ++i) {
      if (part.name != "rotor" + std::to_string(i + 1) || part.vertices_m.empty()) continue;
      const auto [lo, hi] = assets::partBounds(part);
      propeller_hub_B_m_[i] = 0.5 * (lo + hi);
    }
  }
  // Each rotor's angle follows its simulated speed, every physics tick.
  sim.onIntegrated([this](const Simulation& s) {
    const RotorVector w_radps = s.rotorSpeeds_radps();
    for (std::size_t i = 0; i < rotor_angle_rad_.size(); ++i) {
      rotor_angle_rad_[i] = std::remainder(
          rotor_angle_rad_[i] + rotor_spin_[i] * w_radps[static_cast<Eigen::Index>(i)] * s.dt_s(), 2.0 * M_PI);
    }
  });
}

std::int64_t VideoObserver::frameTick(std::int64_t k) const {
  return std::llround(static_cast<double>(k) * ticks_per_frame_);
}

void VideoObserver::watchEvents(const Simulation& sim) {
  const int target = sim.state().target;
  if (target != last_target_ && target >= 0) {
    // A job's next branch: its own cut, its own depth (the way home keeps the last one's).
    last_target_ = target;
    depth_reached_m_ = 0.0;
    blade_window_.clear();
  }
  const cutting::CutStatus* cs = sim.cutStatus();
  if (cs == nullptr) return;
  if (!cs->separated()) depth_reached_m_ = std::max(depth_reached_m_, cs->depth_m);
  const std::string where = target >= 0 ? " (branch " + std::to_string(target) + ")" : "";
  using Kind = render::HudEvent::Kind;
  if (cs->first_contact_s && cs->first_contact_s != seen_contact_s_) {
    seen_contact_s_ = cs->first_contact_s;
    events_.push_back({Kind::Contact, *cs->first_contact_s, "contact" + where});
  }
  if (cs->separation_s && cs->separation_s != seen_separation_s_) {
    seen_separation_s_ = cs->separation_s;
    separation_depth_fraction_ = cs->diameter_m > 0 ? std::max(depth_reached_m_, cs->depth_m) / cs->diameter_m : 0.0;
    if (cs->separation == cutting::Separation::Snapped) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "snap at %.0f %% depth", 100.0 * separation_depth_fraction_);
      events_.push_back({Kind::Snap, *cs->separation_s, buf + where});
    } else {
      events_.push_back({Kind::Separation, *cs->separation_s, "cut through" + where});
    }
  }
  if (cs->failure_s && cs->failure_s != seen_failure_s_) {
    seen_failure_s_ = cs->failure_s;
    events_.push_back({Kind::Failure, *cs->failure_s, std::string("FAIL ") + cutting::toString(cs->failure) + where});
  }
  // An impact on the blade after the separation: the blade loses more than kImpactDrop_radps in
  // kImpactWindow_s. Free, it coasts down at about 100 rad/s^2 (a few rad/s in such a window), so a
  // drop that fast is the piece (or the stump) striking it.
  constexpr double kImpactWindow_s = 0.010, kImpactDrop_radps = 10.0, kImpactDebounce_s = 0.2;
  const double t_s = sim.state().t_s;
  if (!cs->separated()) return;
  blade_window_.emplace_back(t_s, cs->blade_speed_radps);
  while (!blade_window_.empty() && blade_window_.front().first < t_s - kImpactWindow_s - 1e-9) blade_window_.pop_front();
  double w_max = -1e300;
  for (const auto& [t, w] : blade_window_) w_max = std::max(w_max, w);
  const double drop = w_max - cs->blade_speed_radps;
  if (drop > kImpactDrop_radps && (!last_impact_s_ || t_s - *last_impact_s_ > kImpactDebounce_s)) {
    last_impact_s_ = t_s;
    char buf[96];
    std::snprintf(buf, sizeof buf, "impact on the blade: -%.0f rad/s in %.0f ms", drop, kImpactWindow_s * 1e3);
    events_.push_back({Kind::Impact, t_s, buf + where});
  }
}

void VideoObserver::onSample(const Simulation& sim) {
  watchEvents(sim);
  // A frame is due at the tick nearest k / fps; above the physics rate several k share a tick and
  // the frame is repeated, so that the video time stays the simulated time.
  int due = 0;
  while (frameTick(next_frame_) <= sim.state().tick) {
    ++next_frame_;
    ++due;
  }
  if (due == 0) return;
  const TelemetryRow& row = sim.state().sample;
  eso_history_.emplace_back(row.eso_dist[1], row.dist_true[1]);
  history_t_s_.push_back(sim.state().t_s);
  Eigen::Vector3d attitude_error_rad = row.euler_rad - row.euler_ref_rad;
  attitude_error_rad[2] = std::remainder(attitude_error_rad[2], 2.0 * M_PI);
  attitude_error_history_rad_.push_back(attitude_error_rad);
  cutting_force_history_N_.push_back(row.cutting_force_N);
  blade_speed_history_radps_.push_back(row.blade_speed_radps);
  depth_reached_m_ = std::max(depth_reached_m_, row.cut_depth_m);
  if (eso_history_.size() > kHistoryFrames) {
    eso_history_.erase(eso_history_.begin());
    history_t_s_.erase(history_t_s_.begin());
    attitude_error_history_rad_.erase(attitude_error_history_rad_.begin());
    cutting_force_history_N_.erase(cutting_force_history_N_.begin());
    blade_speed_history_radps_.erase(blade_speed_history_radps_.begin());
  }
  // Events older than the charts' window and their banners are of no more use.
  const double window_s = static_cast<double>(kHistoryFrames) / fps_;
  while (!events_.empty() && events_.front().t_s < sim.state().t_s - window_s - render::kBannerSeconds) {
    events_.erase(events_.begin());
  }
  const render::Snapshot snap = sim.snapshot(airframe_parts_, rotor_angle_rad_, propeller_hub_B_m_);
  const render::Overlay ov = overlay(sim);
  for (int i = 0; i < due; ++i) {
    if (on_frame_) on_frame_(snap);
    sink_->frame(snap, ov);
  }
}

int VideoObserver::close() {
  sink_->close();
  return sink_->frames();
}

render::Overlay VideoObserver::overlay(const Simulation& sim) const {
  const TelemetryRow& row = sim.state().sample;
  render::Overlay ov;
  ov.t_s = sim.state().t_s;
  // A pruning job's HUD names the branch flown to or cut by its tree.branches index, from 0, as
  // summary.json and the job's top view do.
  ov.phase = phaseText(row.phase, sim.state().target, static_cast<int>(sim.scenario().tree.branches.size()));
  ov.controller = sim.flightStack().law().name();
  ov.saw_state = nameOf(cutting::kSawStateNames, row.saw_state);
  ov.allocation_mode = control::toString(row.allocation_mode);
  ov.euler_rad = row.euler_rad;
  ov.euler_ref_rad = row.euler_ref_rad;
  ov.cut_depth_m = row.cut_depth_m;
  ov.cutting_force_N = row.cutting_force_N;
  ov.blade_speed_radps = row.blade_speed_radps;
  ov.eso_history = eso_history_;
  ov.history_t_s = history_t_s_;
  ov.attitude_error_history_rad = attitude_error_history_rad_;
  ov.cutting_force_history_N = cutting_force_history_N_;
  ov.blade_speed_history_radps = blade_speed_history_radps_;
  ov.events = events_;
  ov.chart_window_s = static_cast<double>(kHistoryFrames) / fps_;
  if (const cutting::CutStatus* cs = sim.cutStatus()) {
    ov.cut_diameter_m = cs->diameter_m;
    if (cs->separated()) ov.cut_depth_m = std::max(ov.cut_depth_m, depth_reached_m_);  // the depth reached stays
    CutHudState hud;
    hud.phase = row.phase;
    hud.engaged = cs->engaged;
    hud.separated = cs->separated();
    if (hud.separated) hud.separation = nameOf(cutting::kSeparationNames, cs->separation);
    hud.separation_depth_fraction = separation_depth_fraction_;
    if (cs->failure != cutting::CutFailure::None) hud.failure = cutting::toString(cs->failure);
    ov.checks_status = cutStatusText(hud);
  } else {
    ov.checks_status = std::string("exit: ") + toString(sim.state().exit_status);
  }
  return ov;
}

render::Snapshot Simulation::snapshot(const std::vector<std::string>& airframe_parts,
                                      const std::vector<double>& rotor_angle_rad,
                                      const std::vector<Eigen::Vector3d>& propeller_hub_B_m) const {
  const Scenario& sc = plant_scenario_;  // the meshes as the physics has them (scaled copies)
  const physics::BodyState& truth = state_.truth;
  render::Snapshot snap;
  snap.t_s = state_.t_s;
  Eigen::Isometry3d T_WB = Eigen::Isometry3d::Identity();
  T_WB.linear() = truth.q_WB.toRotationMatrix();
  T_WB.translation() = truth.p_WB_m;
  const bool propellers = !sc.robot.propeller_mesh.empty();
  for (const std::string& part : airframe_parts) {
    Eigen::Vector3f rgb(0.78f, 0.76f, 0.72f);  // airframe grey
    if (part.rfind("rotor", 0) == 0) {
      if (propellers) continue;  // the propeller file brings its own blur disc
      rgb = {0.15f, 0.15f, 0.17f};
    }
    if (part.rfind("duct", 0) == 0) rgb = {0.20f, 0.35f, 0.65f};
    if (part == "cutter_arm" || part == "saw_motor") rgb = {0.85f, 0.45f, 0.10f};
    if (part.rfind("leg", 0) == 0 || part.rfind("skid", 0) == 0) rgb = {0.25f, 0.25f, 0.25f};
    snap.objects.push_back({airframeMeshPath(), part, T_WB, rgb});
  }
  if (propellers) {
    // Each propeller at its rotor's simulated angle: at 30 frames per second a rotor turning
    // ~400 rad/s moves ~13 rad a frame, so it strobes as it would on a real camera.
    for (std::size_t i = 0; i < propeller_hub_B_m.size() && i < rotor_angle_rad.size(); ++i) {
      Eigen::Isometry3d T_BR = Eigen::Isometry3d::Identity();
      T_BR.translation() = propeller_hub_B_m[i];
      T_BR.linear() = Eigen::AngleAxisd(rotor_angle_rad[i], Eigen::Vector3d::UnitZ()).toRotationMatrix();
      snap.objects.push_back({sc.robot.propeller_mesh, "propeller", T_WB * T_BR, {0.10f, 0.10f, 0.11f}});
      // The disc the spinning propeller sweeps, as a camera blurs it.
      snap.objects.push_back({sc.robot.propeller_mesh, "blur_disc", T_WB * T_BR, {0.15f, 0.15f, 0.17f}, 0.22f});
    }
  }
  // The robot's own contact point, unless the mission's scene has a cut point of its own.
  snap.cut_point_W_m = truth.p_WB_m + truth.q_WB * sc.robot.contact_point_m;
  snap.tool_W_m = snap.cut_point_W_m;
  mission_->addToSnapshot(snap);
  snap.focus_W_m = truth.p_WB_m;
  snap.robot_yaw_rad = eulerZyxFromQuaternion(truth.q_WB)[2];
  return snap;
}

}  // namespace skyprune::sim
