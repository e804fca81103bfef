// A blade whose spin axis is tilted 20 deg about x_B (docs/model.md, "Tilted blades") cuts into the
// branch: its hinge holds the axis where the robot file puts it, and the cut's geometry follows
// that axis: the kerf's walls are cut in the tilted plane (the blade does not bind against them),
// and the cutting and feed forces on the blade lie in that plane, the main force along a x feed
// (with a component along z_B of sin 20 deg of it, which a level blade's never has).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <btBulletDynamicsCommon.h>

#include "../physics/cut_world.h"
#include "cutting/cut_engine.h"

namespace skyprune::cutting {
namespace {

using physics::test_support::CutWorld;

Eigen::Vector3d toEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

TEST(TiltedBlade, TheKerfAndTheForcesFollowTheSpinAxis) {
  const double tilt_rad = 20.0 * M_PI / 180.0;
  const Eigen::Vector3d axis_B(0.0, -std::sin(tilt_rad), std::cos(tilt_rad));  // +20 deg about x_B
  const auto [q, D, half_width_x] = physics::test_support::defaultBranchSection(0.5);
  const SawGeometry saw;
  physics::SawBodyParams sp;
  sp.axis_B = axis_B;
  // The blade plane (normal axis_B) contains x_B, so through the branch axis at y = 0 it meets the
  // branch at the centre's height, where the section's near edge is D / (2 cos lean) from the axis
  // along x, as for a level blade. The rim starts 2 mm short of the bark.
  const Eigen::Vector3d centre_W(q.x() - half_width_x - saw.blade_radius_m - 2.0e-3, 0.0, q.z());
  const double feed_mps = 0.03;
  CutWorld w(physics::WorldParams{.rate_hz = 1000.0, .gravity_mps2 = 0.0}, centre_W - sp.centre_B_m,
             Eigen::Quaterniond::Identity(), Eigen::Vector3d(feed_mps, 0.0, 0.0), "tilted_blade", sp);
  CutEngineParams p;
  p.species = {"eucalyptus", 900.0, 55e6, 12e9, 33.0, 0.6, 0.3};  // assets/wood_species.yaml
  CutEngine engine(w.world, *w.saw, *w.tree, p);
  w.saw->setSpeed(900.0);
  engine.setMotorEnabled(true);
  btRigidBody& frame = w.world.airframeBody();
  double worst_force_off_plane = 0.0, worst_axis_rad = 0.0, max_tilt_rad = 0.0;
  int force_samples = 0;
  Eigen::Vector3d force_sum_W = Eigen::Vector3d::Zero();
  for (int k = 0; k < 400; ++k) {  // 0.4 s at 3 cm/s: about 10 mm into the wood
    const double t_s = k * 1e-3;
    // The airframe flown at the feed speed, level (the feed controller's job in a run).
    frame.setLinearVelocity(btVector3(feed_mps, 0.0, 0.0));
    frame.setAngularVelocity(btVector3(0.0, 0.0, 0.0));
    engine.beforeStep(t_s, 1e-3);
    // What the cut put on the blade this step (no gravity: the cutting and feed forces alone).
    const Eigen::Vector3d F_W = toEigen(w.saw->body().getTotalForce());
    if (engine.status().engaged && F_W.norm() > 1.0) {
      const Eigen::Vector3d a_W = w.saw->axis_W();
      worst_force_off_plane = std::max(worst_force_off_plane, std::abs(F_W.dot(a_W)) / F_W.norm());
      force_sum_W += F_W;
      ++force_samples;
    }
    w.world.step();
    engine.afterStep(t_s + 1e-3);
    const btQuaternion q_WB = frame.getOrientation();
    const Eigen::Matrix3d R_WB = Eigen::Quaterniond(q_WB.w(), q_WB.x(), q_WB.y(), q_WB.z()).toRotationMatrix();
    worst_axis_rad = std::max(worst_axis_rad, std::acos(std::clamp(w.saw->axis_W().dot(R_WB * axis_B), -1.0, 1.0)));
    if (engine.status().engaged) max_tilt_rad = std::max(max_tilt_rad, engine.status().tilt_rad);
  }
  const CutStatus& st = engine.status();
  ASSERT_TRUE(st.engaged) << "the tilted blade should be in the wood";
  EXPECT_GT(st.depth_m, 5.0e-3);  // measured 9.4 mm
  EXPECT_EQ(st.failure, CutFailure::None);
  // The hinge holds the tilted axis: within 0.1 deg (its constraint error under the cut's load;
  // measured 7e-5 deg).
  EXPECT_LT(worst_axis_rad, 0.1 * M_PI / 180.0);
  // The kerf's walls were cut in the blade's own plane: the blade stays within 0.1 deg of them,
  // under the ~0.9 deg where it binds (a kerf in the level plane would stand 20 deg off; measured
  // 0.025 deg).
  EXPECT_LT(max_tilt_rad, 0.1 * M_PI / 180.0);
  // Every force the cut put on the blade lies in its plane (1e-6 of its size: rounding).
  ASSERT_GT(force_samples, 50);
  EXPECT_LT(worst_force_off_plane, 1e-6);
  // The main force along -(a x feed) = -(0, cos 20, sin 20) for a feed along +x: its share along z_B
  // is tan 20 of its share along y_B (0.3640), within 2 % (the feed wanders a little off x in the
  // plane; measured 0.3637).
  const Eigen::Vector3d mean_F = force_sum_W / force_samples;
  RecordProperty("depth_mm", std::to_string(st.depth_m * 1e3));
  RecordProperty("max_tilt_deg", std::to_string(max_tilt_rad * 180.0 / M_PI));
  RecordProperty("axis_error_deg", std::to_string(worst_axis_rad * 180.0 / M_PI));
  RecordProperty("force_z_over_y", std::to_string(mean_F.z() / mean_F.y()));
  ASSERT_GT(std::abs(mean_F.y()), 1.0);
  EXPECT_NEAR(mean_F.z() / mean_F.y(), std::tan(tilt_rad), 0.02 * std::tan(tilt_rad));
}

}  // namespace
}  // namespace skyprune::cutting
