// The plant (physics) and the allocator (control) agree (docs/model.md section 2): the rotor bank's
// wrench is the controller's effectiveness matrix times w^2, and what the duct allocator says it
// achieves is what the duct pair produces. Here because it needs both modules.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <random>
#include <sstream>
#include <string>

#include "control/allocation.h"
#include "physics/actuators.h"

using skyprune::physics::DuctPair;
using skyprune::physics::DuctParams;
using skyprune::physics::RotorBank;
using skyprune::physics::RotorBankParams;
using skyprune::physics::RotorWrench;

// Relative agreement of two evaluations of the same sums of k w^2 products: a few ulps.
constexpr double kRelExact = 1e-12;

static std::string str(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(17);
  os << v.transpose();
  return os.str();
}

static skyprune::control::RotorGeometry geometryOf(const RotorBankParams& p) {
  skyprune::control::RotorGeometry g;
  g.arm_length_m = p.arm_length_m;
  g.k_f = p.k_f;
  g.k_m = p.k_m;
  g.omega_min_radps = p.omega_min_radps;
  g.omega_max_radps = p.omega_max_radps;
  return g;
}

// The plant (physics) and the allocator (control) must agree on U = M w^2, row for row: collective
// thrust along z_B, then roll, pitch, yaw torques. Seeded sweep over the speed range.
TEST(PlantAllocatorTest, RotorWrenchEqualsEffectivenessTimesOmegaSquared) {
  const RotorBankParams p;
  RotorBank bank(p);
  const Eigen::Matrix4d M = skyprune::control::rotorEffectiveness(geometryOf(p));
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> speed(p.omega_min_radps, p.omega_max_radps);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector4d omega(speed(rng), speed(rng), speed(rng), speed(rng));
    SCOPED_TRACE("omega " + str(omega));
    bank.setSpeeds(omega);
    ASSERT_EQ(bank.speeds_radps(), omega);
    const RotorWrench w = bank.wrench(Eigen::Vector3d::Zero());
    const Eigen::Vector4d w2 = omega.cwiseProduct(omega);
    const Eigen::Vector4d U = M * w2;
    const Eigen::Vector4d scale = M.cwiseAbs() * w2;  // no cancellation in the bound
    EXPECT_NEAR(w.force_B_N.z(), U[0], kRelExact * scale[0]);
    EXPECT_NEAR(w.torque_B_Nm.x(), U[1], kRelExact * scale[1]);
    EXPECT_NEAR(w.torque_B_Nm.y(), U[2], kRelExact * scale[2]);
    EXPECT_NEAR(w.torque_B_Nm.z(), U[3], kRelExact * scale[3]);
    EXPECT_EQ(w.force_B_N.x(), 0.0);
    EXPECT_EQ(w.force_B_N.y(), 0.0);
    EXPECT_EQ(w.gyroscopic_B_Nm, Eigen::Vector3d::Zero());
  }
}

// Ducts: the yaw and feed the allocator reports are the duct pair's torque and force.
TEST(PlantAllocatorTest, DuctAllocationIsWhatTheDuctsProduce) {
  const DuctParams p0;
  const skyprune::control::DuctResult r =
      skyprune::control::allocateDucts(skyprune::control::DuctGeometry{p0.half_spacing_m, p0.max_thrust_N}, 12.0, 1.5);
  DuctPair ducts(p0);
  ducts.step(r.left_N, r.right_N, 1e3);
  EXPECT_NEAR(ducts.wrench().torque_B_Nm.z(), r.achieved_yaw_Nm, kRelExact * 30.0);
  EXPECT_NEAR(ducts.wrench().force_B_N.x(), r.achieved_feed_N, kRelExact * 30.0);
}
