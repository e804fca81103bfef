// Micro-benchmarks of the flight-control stack: one control tick, the three attitude stacks behind
// sim::AttitudeStack, and the MPC's box QP at its default horizon.
//
// Inputs vary from one iteration to the next through a precomputed table indexed by the iteration
// count (a table lookup costs a few cycles, a sin() in the loop would be measured as control
// work). Every output goes through benchmark::DoNotOptimize, so the compiler cannot drop the work.
// The state of the observers and controllers evolves as in flight: each iteration is the next
// control period, not a fresh start.

#include "control/allocation.h"
#include "control/box_qp.h"
#include "control/eso.h"
#include "control/mpc.h"
#include "control/nftsm.h"
#include "physics/frames.h"
#include "sim/attitude_stack.h"
#include "sim/config.h"
#include "sim/robot_geometry.h"

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace {

using namespace skyprune;

constexpr double kControlRate_hz = 500.0;  // the default attitude loop
constexpr double kControlDt_s = 1.0 / kControlRate_hz;
const Eigen::Vector3d kInertia_kgm2{0.45, 0.80, 1.20};
const Eigen::Vector3d kTorqueLimit_Nm{33.0, 33.0, 2.5};

/// One control period's worth of inputs: a slow attitude sine with small noise-like wiggles, as the
/// sensors would report in a tracking manoeuvre.
struct TickInput {
  Eigen::Vector3d euler_rad;
  Eigen::Vector3d euler_rate_radps;
  Eigen::Vector3d angle_ref_rad;
  Eigen::Vector3d rate_ref_radps;
  Eigen::Vector3d accel_ref_radps2;
  Eigen::Vector3d applied_torque_Nm;
  double collective_N;
};

/// A power of two, so the index is a mask; long enough that the branch predictor cannot learn it.
constexpr std::size_t kTableSize = 1024;

std::vector<TickInput> makeInputTable() {
  std::vector<TickInput> table(kTableSize);
  for (std::size_t k = 0; k < kTableSize; ++k) {
    const double t = static_cast<double>(k) * kControlDt_s;
    // A small incommensurate term keeps neighbouring entries from being exact repeats.
    const double wiggle = 1e-3 * std::sin(37.0 * static_cast<double>(k));
    TickInput& in = table[k];
    for (int i = 0; i < 3; ++i) {
      const double f_hz = 0.5 - 0.1 * i;
      const double w = 2.0 * M_PI * f_hz;
      const double amplitude = i == 2 ? 0.2 : 0.15;
      in.angle_ref_rad[i] = amplitude * std::sin(w * t);
      in.rate_ref_radps[i] = amplitude * w * std::cos(w * t);
      in.accel_ref_radps2[i] = -amplitude * w * w * std::sin(w * t);
      // Tracking with a lag of a few ms and a little error.
      in.euler_rad[i] = amplitude * std::sin(w * (t - 0.004)) + wiggle;
      in.euler_rate_radps[i] = amplitude * w * std::cos(w * (t - 0.004)) + 10.0 * wiggle;
      in.applied_torque_Nm[i] = (i == 2 ? 0.3 : 2.0) * std::sin(w * t + 0.3) + wiggle;
    }
    in.collective_N = 88.3 + 2.0 * std::sin(2.0 * M_PI * 0.7 * t) + wiggle;
  }
  return table;
}

const std::vector<TickInput>& inputTable() {
  static const std::vector<TickInput> table = makeInputTable();
  return table;
}

// One control tick as the loop runs it for ESO-NFTSM: observers, control law, allocation. The
// achieved torque of the allocation is fed back to the observers on the next tick (the loop's one
// backward edge), so the three stages are chained as in flight.
void BM_ControlTick(benchmark::State& state) {
  const sim::ControllerConfig cc;
  const Eigen::Vector3d b0 = kInertia_kgm2.cwiseInverse();
  std::array<control::Eso, 3> eso{control::Eso(sim::toEsoConfig(cc.eso, 0), b0[0]),
                                  control::Eso(sim::toEsoConfig(cc.eso, 1), b0[1]),
                                  control::Eso(sim::toEsoConfig(cc.eso, 2), b0[2])};
  const std::array<control::NftsmAxis, 3> law{control::NftsmAxis(sim::toNftsmConfig(cc.nftsm, 0)),
                                              control::NftsmAxis(sim::toNftsmConfig(cc.nftsm, 1)),
                                              control::NftsmAxis(sim::toNftsmConfig(cc.nftsm, 2))};
  const sim::RobotConfig robot;  // the robot file's defaults
  const control::Allocator allocator(sim::rotorGeometry(robot), sim::ductGeometry(robot));

  const std::vector<TickInput>& table = inputTable();
  for (int i = 0; i < 3; ++i) eso[static_cast<std::size_t>(i)].reset(table[0].euler_rad[i], table[0].euler_rate_radps[i]);
  Eigen::Vector3d applied_Nm = Eigen::Vector3d::Zero();
  std::size_t k = 0;

  for (auto _ : state) {
    const TickInput& in = table[k++ & (kTableSize - 1)];
    control::AllocatorInput ain{};
    for (int i = 0; i < 3; ++i) {
      const auto axis = static_cast<std::size_t>(i);
      const control::Eso::Output z = eso[axis].update({in.euler_rad[i], applied_Nm[i]}, kControlDt_s);
      control::NftsmAxis::Input nin{};
      nin.angle_rad = in.euler_rad[i];
      nin.rate_radps = in.euler_rate_radps[i];
      nin.angle_ref_rad = in.angle_ref_rad[i];
      nin.rate_ref_radps = in.rate_ref_radps[i];
      nin.accel_ref_radps2 = in.accel_ref_radps2[i];
      nin.disturbance_radps2 = z.disturbance_radps2;
      nin.b0 = b0[i];
      const control::NftsmAxis::Output u = law[axis].update(nin);
      ain.torque_Nm[i] = std::clamp(u.u, -kTorqueLimit_Nm[i], kTorqueLimit_Nm[i]);
    }
    ain.collective_N = in.collective_N;
    ain.feed_N = 0.0;
    ain.contact_weight = 0.0;
    ain.x_T_m = robot.contact_point_m.x();
    const control::AllocatorOutput aout = allocator.update(ain);
    applied_Nm = aout.achieved_torque_Nm;
    benchmark::DoNotOptimize(aout);
  }
}
BENCHMARK(BM_ControlTick);

// sim::AttitudeStack::update for one controller type: the three observers plus that type's law
// (no allocation). Readings carry a quaternion and body rates for the PID's attitude/rate loops.
void attitudeStackBenchmark(benchmark::State& state, const char* type) {
  sim::ControllerConfig cc;
  cc.type = type;
  sim::AttitudeStack stack(cc, kInertia_kgm2, kTorqueLimit_Nm);

  // Readings precomputed per table entry: the quaternion conversion belongs to the sensors.
  const std::vector<TickInput>& table = inputTable();
  std::vector<sim::AttitudeReadings> readings(kTableSize);
  std::vector<sim::AttitudeTargets> targets(kTableSize);
  for (std::size_t k = 0; k < kTableSize; ++k) {
    const TickInput& in = table[k];
    readings[k] = {quaternionFromEulerZyx(in.euler_rad), in.euler_rad, in.euler_rate_radps, in.euler_rate_radps};
    targets[k] = {in.angle_ref_rad, in.rate_ref_radps, in.accel_ref_radps2};
  }
  stack.reset(readings[0]);

  Eigen::Vector3d applied_Nm = Eigen::Vector3d::Zero();
  const Eigen::Vector3d unallocated_Nm = Eigen::Vector3d::Zero();
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t j = k++ & (kTableSize - 1);
    const sim::AttitudeCommand cmd = stack.update(readings[j], targets[j], applied_Nm, unallocated_Nm, kControlDt_s);
    // Stands in for the allocator: what was commanded is what was achieved.
    applied_Nm = cmd.torque_B_Nm;
    benchmark::DoNotOptimize(cmd);
  }
}

void BM_AttitudeStackNftsm(benchmark::State& state) { attitudeStackBenchmark(state, "nftsm"); }
void BM_AttitudeStackMpc(benchmark::State& state) { attitudeStackBenchmark(state, "mpc"); }
void BM_AttitudeStackPid(benchmark::State& state) { attitudeStackBenchmark(state, "pid"); }
BENCHMARK(BM_AttitudeStackNftsm);
BENCHMARK(BM_AttitudeStackMpc);
BENCHMARK(BM_AttitudeStackPid);

// The condensed MPC QP of the roll axis at the default horizon (0.12 s at 500 Hz: N = 60), solved
// warm-started from the previous solution as the MPC does each tick. The gradient is that of an
// unconstrained plan u*(k) = A exp(-k / 12) (g = -H u*), with A swept over the table so that some
// ticks leave every bound inactive and others saturate the first moves.
// Argument: 0 = small errors (interior optimum), 1 = large errors (active bounds).
void BM_BoxQp(benchmark::State& state) {
  const sim::ControllerConfig cc;
  const double u_max_Nm = kTorqueLimit_Nm[0];
  const control::MpcAxis mpc(sim::toMpcConfig(cc.mpc), kInertia_kgm2[0], kControlDt_s, -u_max_Nm, u_max_Nm);
  const Eigen::Index n = mpc.horizonSteps();
  const control::BoxQpSolver solver(mpc.hessian());
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, -u_max_Nm);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(n, u_max_Nm);

  const double scale = state.range(0) == 0 ? 0.5 : 3.0;  // peak |u*| relative to the bound
  constexpr std::size_t kCases = 64;
  std::vector<Eigen::VectorXd> gradients(kCases);
  for (std::size_t c = 0; c < kCases; ++c) {
    const double amplitude = scale * u_max_Nm * std::sin(2.0 * M_PI * static_cast<double>(c) / kCases + 0.2);
    Eigen::VectorXd u_star(n);
    for (Eigen::Index k = 0; k < n; ++k) u_star[k] = amplitude * std::exp(-static_cast<double>(k) / 12.0);
    gradients[c] = -(mpc.hessian() * u_star);
  }

  Eigen::VectorXd warm = Eigen::VectorXd::Zero(n);
  long iterations = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const control::BoxQpResult r = solver.solve(gradients[k++ & (kCases - 1)], lo, hi, warm);
    iterations += r.iterations;
    warm = r.x;
    benchmark::DoNotOptimize(r.x.data());
  }
  state.counters["N"] = static_cast<double>(n);
  state.counters["qp_iters"] = benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_BoxQp)->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();
