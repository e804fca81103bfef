// The flight stack as one unit, without Bullet: closed loop on a rigid body integrated here, the
// bumpless switch to the contact point, the land detector, limits and the gyro filter.
#include "control/builtin_controllers.h"
#include "control/flight_stack.h"
#include "common/frames.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

using namespace skyprune;
using namespace skyprune::control;

namespace {

constexpr double kDt_s = 0.002;  // 500 Hz, the default control rate

FlightStackConfig config() {
  FlightStackConfig c;
  c.control_dt_s = kDt_s;
  c.position_divisor = 5;
  c.torque_limit_Nm = {33.0, 33.0, 2.5};
  c.position.mass_kg = c.mass_kg;
  for (skyprune::RotorSpec& r : c.rotors) r.omega_min_radps = 80.0;
  return c;
}

std::unique_ptr<AttitudeController> law(const std::string& type, const FlightStackConfig& c) {
  ControllerContext ctx;
  ctx.rate_hz = 1.0 / c.control_dt_s;
  ctx.inertia_kgm2 = c.inertia_kgm2;
  ctx.torque_limit_Nm = c.torque_limit_Nm;
  if (type == "mpc") return std::make_unique<MpcAttitudeController>(MpcConfig{}, ctx);
  if (type == "pid") return std::make_unique<PidAttitudeController>(Px4PidConfig{}, ctx);
  return std::make_unique<NftsmAttitudeController>(NftsmConfig{});
}

/// Rotation of a rigid body with the stack's nominal inertia, small angles (Euler rates = body
/// rates), driven by the torque the rotor speeds really make (M w^2) and a disturbance.
struct RigidBody {
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_radps = Eigen::Vector3d::Zero();
  void step(const FlightStackConfig& c, const FlightCommands& cmd, const Eigen::Vector3d& tau_dist_Nm) {
    const Eigen::Vector4d U = rotorEffectiveness(c.rotors) * cmd.rotor_omega_radps.cwiseAbs2();
    Eigen::Vector3d tau_Nm = U.tail<3>() + tau_dist_Nm;
    tau_Nm.z() += c.ducts.half_spacing_m * (cmd.duct_right_N - cmd.duct_left_N);
    rate_radps += kDt_s * tau_Nm.cwiseQuotient(c.inertia_kgm2);
    euler_rad += kDt_s * rate_radps;
  }
  FlightReadings readings(const Eigen::Vector3d& p_W_m) const {
    FlightReadings r;
    r.q_WB = quaternionFromEulerZyx(euler_rad);
    r.gyro_B_radps = rate_radps;
    r.p_W_m = p_W_m;
    return r;
  }
};

FlightTargets level(const Eigen::Vector3d& p_W_m) {
  FlightTargets t;
  t.p_ref_W_m = p_W_m;
  t.roll_pitch = AttitudeTargets{};
  return t;
}

/// A law that records what it is shown and returns a fixed torque.
class Recorder final : public AttitudeController {
 public:
  Eigen::Vector3d torque_Nm = Eigen::Vector3d::Zero();
  AttitudeObservation last;
  int resets = 0, updates = 0;
  bool observer = false;
  void reset(const AttitudeObservation&) override { ++resets; }
  Eigen::Vector3d update(const AttitudeObservation& obs) override {
    last = obs;
    ++updates;
    return torque_Nm;
  }
  bool usesObserver() const override { return observer; }
  const char* name() const override { return "recorder"; }
};

}  // namespace

TEST(FlightStackTest, EveryLawLevelsTheBodyFromATiltedStart) {
  // 0.2 rad roll, -0.15 rad pitch, 0.1 rad yaw, at rest: level within 0.01 rad after 4 s, for each
  // law, with a 1.5 N m pitch disturbance for the ESO-NFTSM (its observer takes it out).
  constexpr double kTol_rad = 0.01;
  for (const std::string type : {"nftsm", "mpc", "pid"}) {
    const FlightStackConfig c = config();
    FlightStack stack(c, law(type, c));
    RigidBody body;
    body.euler_rad = {0.2, -0.15, 0.1};
    const Eigen::Vector3d p_W_m(0.0, 0.0, 2.0);
    const Eigen::Vector3d tau_dist_Nm(0.0, type == "nftsm" ? 1.5 : 0.0, 0.0);
    for (int k = 0; k < 2000; ++k) {
      body.step(c, stack.update(body.readings(p_W_m), level(p_W_m), k * kDt_s), tau_dist_Nm);
    }
    EXPECT_LT(body.euler_rad.cwiseAbs().maxCoeff(), kTol_rad) << type << ": " << body.euler_rad.transpose();
    if (type == "nftsm") {
      // The ESO's z3 has converged on the disturbance: tau / J_yy.
      EXPECT_NEAR(stack.commands().eso_disturbance_radps2.y(), 1.5 / c.inertia_kgm2.y(), 0.1 * 1.5 / c.inertia_kgm2.y());
    }
  }
}

/// The readings after flying `stack` 200 control ticks at hover from a 0.02 rad pitch, `twin`
/// (the same stack, never sensing contact) updated on the same readings; then the commands of both
/// at tick 200 for those readings: `twin` without contact, `stack` with the given blades in contact.
struct SwitchedPair {
  FlightCommands plain, switched;
};
SwitchedPair switchAfterHover(const FlightStackConfig& c, FlightStack& stack, FlightStack& twin, unsigned blades) {
  RigidBody body;
  body.euler_rad = {0.0, 0.02, 0.0};
  const Eigen::Vector3d p_W_m(0.0, 0.0, 2.0);
  for (int k = 0; k < 200; ++k) {
    const FlightReadings r = body.readings(p_W_m);
    twin.update(r, level(p_W_m), k * kDt_s);
    body.step(c, stack.update(r, level(p_W_m), k * kDt_s), Eigen::Vector3d::Zero());
  }
  FlightReadings r = body.readings(p_W_m);
  SwitchedPair out;
  out.plain = twin.update(r, level(p_W_m), 200 * kDt_s);
  r.contact_sensed = true;
  r.contact_blades = blades;
  out.switched = stack.update(r, level(p_W_m), 200 * kDt_s);
  return out;
}

TEST(FlightStackTest, SwitchToTheContactPointIsBumpless) {
  // At the instant the contact is sensed the allocation's frame moves to the saw's contact point:
  // the law's pitch torque then carries the frame offset lambda x_T f, and nothing else jumps. A twin
  // stack that never senses contact gives the torque without the switch.
  FlightStackConfig c = config();
  c.switching = AllocationSwitching::Step;
  FlightStack stack(c, law("nftsm", c)), twin(c, law("nftsm", c));
  const auto [plain, switched] = switchAfterHover(c, stack, twin, FlightReadings{}.contact_blades);
  const double offset_Nm = c.contact_point_B_m.x() * plain.collective_N;
  EXPECT_EQ(stack.allocationMode(), AllocationMode::Contact);
  EXPECT_DOUBLE_EQ(switched.contact_weight, 1.0);
  // 1 % of the offset (~60 N m): the law moves by the offset, the roll and yaw torques not at all.
  EXPECT_NEAR(switched.torque_B_Nm.y() - plain.torque_B_Nm.y(), offset_Nm, 0.01 * offset_Nm);
  EXPECT_NEAR(switched.torque_B_Nm.x(), plain.torque_B_Nm.x(), 1e-9);
  // The rotors are asked about the same thrusts: the switch changes the frame, not the output.
  EXPECT_LT((switched.rotor_omega_radps - plain.rotor_omega_radps).cwiseAbs().maxCoeff(), 5.0);
}

TEST(FlightStackTest, EachBladeSwitchesToItsOwnContactPoint) {
  // Two blades meeting the branch at different points along x_B (0.70 m and 0.50 m from the CoM):
  // the blade sensed in contact sets the pivot, so the frame offset lambda x_T f, the torque point
  // and the pivot's inertia (b0) are that blade's; both in contact pivot about the middle.
  FlightStackConfig c = config();
  c.switching = AllocationSwitching::Step;
  const Eigen::Vector3d r0(0.70, 0.0, -0.12), r1(0.50, 0.0, -0.20);
  c.contact_point_B_m = r0;
  c.blade_contact_points_B_m = {r0, r1};
  struct Case {
    unsigned blades;
    Eigen::Vector3d point;
  };
  for (const Case& k : {Case{0b01u, r0}, Case{0b10u, r1}, Case{0b11u, 0.5 * (r0 + r1)}}) {
    FlightStack stack(c, law("nftsm", c)), twin(c, law("nftsm", c));
    const auto [plain, switched] = switchAfterHover(c, stack, twin, k.blades);
    SCOPED_TRACE("blades " + std::to_string(k.blades));
    EXPECT_LT((stack.contactPoint_B_m() - k.point).norm(), 1e-15);
    EXPECT_NEAR(stack.torquePointX_m(), k.point.x(), 1e-15);
    // The frame offset with this blade's lever arm, to the 1 % of the bumpless test above: blade
    // 1's is 5/7 of blade 0's (0.50 against 0.70 m), far outside it.
    const double offset_Nm = k.point.x() * plain.collective_N;
    EXPECT_NEAR(switched.torque_B_Nm.y() - plain.torque_B_Nm.y(), offset_Nm, 0.01 * offset_Nm);
    // b0 is that of the pivot at this blade's point (parallel axes), exactly as the closed form.
    const Eigen::Vector3d J_pivot =
        inertiaAboutPoint(c.inertia_kgm2.asDiagonal(), c.mass_kg, c.com_B_m - k.point).diagonal();
    EXPECT_LT((stack.b0() - J_pivot.cwiseInverse()).cwiseAbs().maxCoeff(), 1e-12);
    // The same rotor thrusts either way: the allocation maps the moment about this point back to
    // the CoM with this lever arm (a wrong one would be off by (x_T0 - x_T1) f, ~18 N m).
    EXPECT_LT((switched.rotor_omega_radps - plain.rotor_omega_radps).cwiseAbs().maxCoeff(), 5.0);
  }
}

TEST(FlightStackTest, PivotMovesWithoutABumpWhenASecondBladeTouches) {
  // In contact on blade 0, then blade 1 touches too: the pivot moves to the middle and the law's
  // pitch torque shifts by (x_mid - x_0) f, the rotors' thrusts staying as they were.
  FlightStackConfig c = config();
  c.switching = AllocationSwitching::Step;
  const Eigen::Vector3d r0(0.70, 0.0, -0.12), r1(0.50, 0.0, -0.12);
  c.contact_point_B_m = r0;
  c.blade_contact_points_B_m = {r0, r1};
  FlightStack stack(c, law("nftsm", c));
  RigidBody body;
  const Eigen::Vector3d p_W_m(0.0, 0.0, 2.0);
  FlightReadings r;
  for (int i = 0; i < 200; ++i) {
    r = body.readings(p_W_m);
    r.contact_sensed = i >= 100;
    r.contact_blades = i >= 100 ? 0b01u : 0u;
    body.step(c, stack.update(r, level(p_W_m), i * kDt_s), Eigen::Vector3d::Zero());
  }
  const FlightCommands before = stack.commands();
  r = body.readings(p_W_m);
  r.contact_sensed = true;
  r.contact_blades = 0b11u;
  const FlightCommands after = stack.update(r, level(p_W_m), 200 * kDt_s);
  EXPECT_NEAR(stack.torquePointX_m(), 0.60, 1e-15);
  const double shift_Nm = (0.60 - 0.70) * after.collective_N;
  EXPECT_NEAR(after.torque_B_Nm.y() - before.torque_B_Nm.y(), shift_Nm, 0.05 * std::abs(shift_Nm));
  EXPECT_LT((after.rotor_omega_radps - before.rotor_omega_radps).cwiseAbs().maxCoeff(), 5.0);
}

TEST(FlightStackTest, BlendedSwitchRampsInAndDropsOutAtOnce) {
  FlightStackConfig c = config();
  c.switching = AllocationSwitching::Blend;
  c.blend_s = 0.1;  // 50 control ticks
  FlightStack stack(c, law("nftsm", c));
  RigidBody body;
  const Eigen::Vector3d p_W_m(0.0, 0.0, 2.0);
  FlightReadings r = body.readings(p_W_m);
  stack.update(r, level(p_W_m), 0.0);
  r.contact_sensed = true;
  for (int k = 1; k <= 25; ++k) stack.update(r, level(p_W_m), k * kDt_s);
  EXPECT_NEAR(stack.commands().contact_weight, 0.5, 1e-12);
  EXPECT_EQ(stack.allocationMode(), AllocationMode::Blend);
  r.contact_sensed = false;
  stack.update(r, level(p_W_m), 26 * kDt_s);
  EXPECT_EQ(stack.commands().contact_weight, 0.0);
}

TEST(FlightStackTest, NoSwitchForALawThatDoesNotUseTheObserver) {
  FlightStackConfig c = config();
  c.switching = AllocationSwitching::Step;
  FlightStack stack(c, law("pid", c));
  FlightReadings r = RigidBody{}.readings({0.0, 0.0, 2.0});
  r.contact_sensed = true;
  stack.update(r, level({0.0, 0.0, 2.0}), 0.0);
  EXPECT_EQ(stack.allocationMode(), AllocationMode::Free);
}

TEST(FlightStackTest, LandDetectorRestartsTheLawUntilTheRobotLeavesTheGround) {
  FlightStackConfig c = config();
  c.landed_below_z_m = 0.1;
  auto recorder = std::make_unique<Recorder>();
  Recorder& rec = *recorder;
  FlightStack stack(c, std::move(recorder));
  for (int k = 0; k < 10; ++k) stack.update(RigidBody{}.readings({0.0, 0.0, 0.05}), level({0.0, 0.0, 2.0}), k * kDt_s);
  EXPECT_EQ(rec.resets, 10);
  for (int k = 10; k < 20; ++k) stack.update(RigidBody{}.readings({0.0, 0.0, 0.15}), level({0.0, 0.0, 2.0}), k * kDt_s);
  EXPECT_EQ(rec.resets, 10);  // airborne: no more restarts, even back below the threshold
  stack.update(RigidBody{}.readings({0.0, 0.0, 0.05}), level({0.0, 0.0, 2.0}), 20 * kDt_s);
  EXPECT_EQ(rec.resets, 10);
  EXPECT_EQ(rec.updates, 21);
}

TEST(FlightStackTest, TheLawSeesReadingsReferencesAndModelAndIsClamped) {
  FlightStackConfig c = config();
  auto recorder = std::make_unique<Recorder>();
  Recorder& rec = *recorder;
  rec.torque_Nm = {1e6, -1e6, 1.0};
  FlightStack stack(c, std::move(recorder));
  RigidBody body;
  body.euler_rad = {0.05, -0.03, 0.2};
  body.rate_radps = {0.1, 0.2, -0.3};
  FlightTargets t = level({0.0, 0.0, 2.0});
  t.roll_pitch->angle_rad = {0.01, 0.02, 0.0};
  t.yaw_rad = 0.3;
  const FlightCommands& cmd = stack.update(body.readings({0.0, 0.0, 2.0}), t, 1.25);
  EXPECT_DOUBLE_EQ(rec.last.t_s, 1.25);
  EXPECT_DOUBLE_EQ(rec.last.dt_s, kDt_s);
  EXPECT_LT((rec.last.attitude_rad - body.euler_rad).norm(), 1e-12);
  EXPECT_LT((rec.last.gyro_B_radps - body.rate_radps).norm(), 1e-12);  // no filter: the raw gyro
  EXPECT_LT((rec.last.reference_rad - Eigen::Vector3d(0.01, 0.02, 0.3)).norm(), 1e-15);
  EXPECT_EQ(rec.last.inertia_kgm2, c.inertia_kgm2);
  // Clamped to the limits about a zero centre (free flight); yaw within its limit passes as asked.
  EXPECT_EQ(cmd.torque_B_Nm, Eigen::Vector3d(33.0, -33.0, 1.0));
}

TEST(FlightStackTest, GyroLowPassIsFirstOrderAtItsCutoff) {
  FlightStackConfig c = config();
  c.gyro_cutoff_hz = 20.0;
  auto recorder = std::make_unique<Recorder>();
  Recorder& rec = *recorder;
  FlightStack stack(c, std::move(recorder));
  RigidBody body;
  stack.update(body.readings({0.0, 0.0, 2.0}), level({0.0, 0.0, 2.0}), 0.0);  // starts at the reading: 0
  body.rate_radps = {1.0, 0.0, 0.0};
  const int n = 10;
  for (int k = 1; k <= n; ++k) stack.update(body.readings({0.0, 0.0, 2.0}), level({0.0, 0.0, 2.0}), k * kDt_s);
  const double alpha = 1.0 - std::exp(-2.0 * M_PI * 20.0 * kDt_s);
  EXPECT_NEAR(rec.last.gyro_B_radps.x(), 1.0 - std::pow(1.0 - alpha, n), 1e-12);
}

TEST(FlightStackTest, RefusesAMissingLaw) {
  EXPECT_THROW(FlightStack(config(), nullptr), std::invalid_argument);
}
