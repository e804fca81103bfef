#include "cutting/cut_engine.h"

#include "cutting/branch_section.h"
#include "cutting/kerf_geometry.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/ConstraintSolver/btGeneric6DofSpring2Constraint.h>

#include <algorithm>
#include <numbers>
#include <cmath>

namespace skyprune::cutting {

namespace {
btVector3 toBt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d toEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
/// Depth as a fraction of D at which the remaining sliver counts as cut through.
constexpr double kThroughFraction = 0.995;
/// Blade speed below which friction holds a blade that no torque drives (rad/s).
constexpr double kAtRest_radps = 0.5;
/// Shallower than the depth capacity by more than this, the housing cannot reach the wood: 10 mm of
/// housing either side of the blade plane on a branch within 45 degrees of square to it, 10 mm of
/// margin. Only saves the contact query: the contact, not the depth, decides depth_limit.
constexpr double kHousingReach_m = 0.02;
/// How far off the bark (m) the blade wakes a branch at rest: ten steps at 1 m/s at 1 kHz (the
/// fastest shipped approach is 0.25 m/s).
constexpr double kWakeReach_m = 0.01;
}  // namespace

CutEngine::CutEngine(physics::World& world, physics::SawBody& saw, physics::Tree& tree, const CutEngineParams& p)
    : world_(world), saw_(saw), tree_(tree), p_(p), motor_model_(p.motor) {}

CutEngine::~CutEngine() { release(); }

CutEngine::Geometry CutEngine::measure() const {
  Geometry g;
  if (tree_.separated()) return g;
  const Eigen::Vector3d c = saw_.centre_W();
  const Eigen::Vector3d a = saw_.axis_W();
  // The segment the blade plane crosses: the engaged one, or found from the planned cut's segment
  // (a bent branch's segments each have their own axis; a rigid one has one segment).
  g.segment = segment_ >= 0 ? segment_ : tree_.cutSegment();
  Eigen::Vector3d o, d;
  for (int pass = 0; pass < 3; ++pass) {
    o = tree_.axisOrigin_W(g.segment);
    d = tree_.axisDirection_W(g.segment);
    const double denom = d.dot(a);
    if (std::abs(denom) < 1e-6) return g;  // branch in the blade plane: no cross-cut geometry
    g.along_m = (c - o).dot(a) / denom;
    const int next = tree_.segmentAt(g.along_m);
    if (segment_ >= 0 || next == g.segment) break;
    g.segment = next;
  }
  if (g.along_m < 0.0 || g.along_m > tree_.params().branch_length_m) return g;
  const Eigen::Vector3d q = o + g.along_m * d;
  Eigen::Vector3d r = q - c;
  r -= r.dot(a) * a;  // in the blade plane
  const double dist = r.norm();
  if (dist < 1e-9) return g;
  g.valid = true;
  g.diameter_m = tree_.diameterAt_m(g.along_m);
  g.depth_m = p_.saw.blade_radius_m + g.diameter_m / 2.0 - dist;
  g.feed_W = r / dist;
  g.contact_W = c + p_.saw.blade_radius_m * g.feed_W;
  g.cut_centre_W = q;
  return g;
}

namespace {
Eigen::Matrix3d toEigen(const btMatrix3x3& m) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = m[i][j];
  return out;
}
}  // namespace

double CutEngine::offsetFromKerfPlane_m() const {
  const btRigidBody& frame = world_.airframeBody();
  const btRigidBody& branch = *tree_.segment(segment_ >= 0 ? segment_ : kept_segment_);
  // The contact point's offset from the kerf's origin normal to the kerf's plane, as cut.
  const Eigen::Vector3d p_W = toEigen(frame.getCenterOfMassTransform() * toBt(contact_B_m_));
  const Eigen::Vector3d o_W = toEigen(branch.getCenterOfMassTransform() * toBt(kerf_origin_branch_m_));
  const Eigen::Vector3d n_W = toEigen(branch.getCenterOfMassTransform().getBasis()) * R_branch_K_.col(2);
  return (p_W - o_W).dot(n_W);
}

bool CutEngine::reentersKeptKerf(const Geometry& g) const {
  if (!kerf_kept_ || g.segment != kept_segment_ || tree_.segment(g.segment) == nullptr) return false;
  // Within the band the blade's plane swept while it cut (a kerf as wide as that band plus a kerf).
  const double off = offsetFromKerfPlane_m();
  return off >= kerf_band_m_[0] - 0.5 * p_.saw.kerf_m && off <= kerf_band_m_[1] + 0.5 * p_.saw.kerf_m;
}

void CutEngine::engage(const Geometry& g, double t_s) {
  btRigidBody& frame = world_.airframeBody();
  btRigidBody* branch = tree_.segment(g.segment);
  if (branch == nullptr) return;
  if (reentersKeptKerf(g)) {
    // Back into the kerf it cut: its walls and bottom are where they were left, and the wood above
    // the bottom is gone (the blade cuts again only below it, applyCuttingForces).
    segment_ = g.segment;
    kerf_kept_ = false;
    status_.engaged = true;
    status_.kerf_engagement = kerfEngagement(p_.saw, deepest_m_);
    if (status_.kerf_engagement >= 1.0) lockKerf(g);
    return;
  }
  kerf_kept_ = false;
  segment_ = g.segment;
  kerf_band_m_ = {0.0, 0.0};
  // The kerf frame at first touch: x along the feed, y sideways in the blade plane, z its normal.
  const Eigen::Vector3d a = saw_.axis_W();
  const Eigen::Vector3d x = g.feed_W;
  Eigen::Matrix3d R_WK;
  R_WK.col(0) = x;
  R_WK.col(1) = a.cross(x);
  R_WK.col(2) = a;
  const btTransform& T_WF = frame.getCenterOfMassTransform();
  const btTransform& T_WBr = branch->getCenterOfMassTransform();
  contact_B_m_ = toEigen(T_WF.inverse() * toBt(g.contact_W));
  kerf_origin_branch_m_ = toEigen(T_WBr.inverse() * toBt(g.contact_W));
  const Eigen::Matrix3d R_WBr = toEigen(T_WBr.getBasis());
  R_branch_K_ = R_WBr.transpose() * R_WK;
  axis_rest_branch_ = R_WBr.transpose() * a;
  walls_rest_z_m_ = 0.0;
  deepest_m_ = 0.0;
  status_.kerf_engagement = 0.0;
  status_.kerf_formed = false;
  axis_at_engagement_W_ = a;
  status_.engaged = true;
  if (!status_.first_contact_s) status_.first_contact_s = t_s;
}

CutEngine::KerfOffset CutEngine::kerfOffset() const {
  const btRigidBody& frame = world_.airframeBody();
  const btRigidBody& branch = *tree_.segment(segment_);
  KerfOffset k;
  const btVector3 p = frame.getCenterOfMassTransform() * toBt(contact_B_m_);
  const btVector3 o = branch.getCenterOfMassTransform() * toBt(kerf_origin_branch_m_);
  k.R_WK = toEigen(branch.getCenterOfMassTransform().getBasis()) * R_branch_K_;
  k.p_W_m = toEigen(p);
  k.d_K_m = k.R_WK.transpose() * toEigen(p - o);
  const btVector3 v = frame.getVelocityInLocalPoint(p - frame.getCenterOfMassPosition()) -
                      branch.getVelocityInLocalPoint(p - branch.getCenterOfMassPosition());
  k.v_K_mps = k.R_WK.transpose() * toEigen(v);
  return k;
}

void CutEngine::lockKerf(const Geometry& g) {
  btRigidBody& frame = world_.airframeBody();
  btRigidBody* branch = tree_.segment(segment_);
  const Eigen::Vector3d a = saw_.axis_W();
  const Eigen::Vector3d x = g.feed_W;
  const Eigen::Vector3d y = a.cross(x);
  btMatrix3x3 basis(x.x(), y.x(), a.x(), x.y(), y.y(), a.y(), x.z(), y.z(), a.z());
  btTransform joint_W(basis, toBt(g.contact_W));
  const btTransform in_frame = frame.getCenterOfMassTransform().inverse() * joint_W;
  const btTransform in_branch = branch->getCenterOfMassTransform().inverse() * joint_W;
  kerf_ = std::make_unique<btGeneric6DofSpring2Constraint>(frame, *branch, in_frame, in_branch);
  kerf_->setLinearLowerLimit(btVector3(1.0, 0.0, 0.0));  // x (feed) free: lower > upper
  kerf_->setLinearUpperLimit(btVector3(-1.0, 0.0, 0.0));
  kerf_->setAngularLowerLimit(btVector3(1.0, 1.0, 1.0));  // every rotation free: a pivot
  kerf_->setAngularUpperLimit(btVector3(-1.0, -1.0, -1.0));
  world_.dynamics().addConstraint(kerf_.get(), true);
  if (walls_row_) {  // the kerf joint holds the blade from now on
    world_.dynamics().removeConstraint(walls_row_.get());
    walls_row_.reset();
  }
  // The joint stops the airframe colliding with the segment it holds (Bullet's linked bodies), as
  // with the rigid branch; the cut's section is shared with the segments either side of the one
  // held (at a joint on the cut, the blade is in both), so those are let through too while the kerf
  // holds the blade: the wood round the kerf is the cut model's, not a solid in the arm's way.
  for (btRigidBody* b : woodAt(segment_)) {
    if (b == branch) continue;
    frame.setIgnoreCollisionCheck(b, true);
    kerf_neighbours_.push_back(b);
  }
  // Tilt from now on against the walls as they were cut.
  axis_at_engagement_W_ = (toEigen(branch->getCenterOfMassTransform().getBasis()) * axis_rest_branch_).normalized();
  status_.kerf_formed = true;
}

std::vector<btRigidBody*> CutEngine::woodAt(int segment) {
  std::vector<btRigidBody*> out;
  if (tree_.separated()) return out;
  out.push_back(tree_.segment(segment));
  if (!tree_.bends()) return out;
  if (btRigidBody* before = segment > 0 ? tree_.segment(segment - 1) : tree_.root()) out.push_back(before);
  if (segment + 1 < tree_.segmentCount()) out.push_back(tree_.segment(segment + 1));
  return out;
}

bool CutEngine::bladeTouchesWoodAt(int segment) {
  for (btRigidBody* b : woodAt(segment)) {
    if (saw_.touches(*b)) return true;
  }
  return false;
}

void CutEngine::release(bool keep_kerf) {
  kerf_kept_ = keep_kerf && segment_ >= 0 && deepest_m_ > 0.0;
  kept_segment_ = kerf_kept_ ? segment_ : -1;
  if (feed_row_) {
    world_.dynamics().removeConstraint(feed_row_.get());
    feed_row_.reset();
  }
  if (walls_row_) {
    world_.dynamics().removeConstraint(walls_row_.get());
    walls_row_.reset();
  }
  if (kerf_) {
    world_.dynamics().removeConstraint(kerf_.get());
    kerf_.reset();
  }
  for (btRigidBody* b : kerf_neighbours_) world_.airframeBody().setIgnoreCollisionCheck(b, false);
  kerf_neighbours_.clear();
  status_.engaged = false;
  status_.kerf_formed = false;
  status_.kerf_engagement = 0.0;
  if (!kerf_kept_) deepest_m_ = 0.0;
  segment_ = -1;
}

void CutEngine::branchSeparatedBy(double t_s, Separation how) {
  if (status_.separated() || how == Separation::None) return;
  // The depth measured before the step: this blade was in the wood when the branch came off.
  const bool in_wood = status_.engaged || status_.depth_m > 0.0;
  release();
  status_.separation = how;
  status_.separation_s = t_s;
  if (btRigidBody* stump = tree_.stump(); stump != nullptr && in_wood) {
    stump->setIgnoreCollisionCheck(&saw_.body(), true);
    blade_in_kerf_ = true;
  }
}

void CutEngine::fail(CutFailure f, double t_s) {
  if (status_.failure != CutFailure::None) return;
  status_.failure = f;
  status_.failure_s = t_s;
  motor_on_ = false;
}

CuttingForces CutEngine::applyCuttingForces(const Geometry& g, double omega, double dt_s) {
  btRigidBody& frame = world_.airframeBody();
  btRigidBody* branch = tree_.segment(segment_);
  const btVector3 p = toBt(g.contact_W);
  const Eigen::Vector3d v_blade =
      toEigen(frame.getVelocityInLocalPoint(p - frame.getCenterOfMassPosition()));
  const Eigen::Vector3d v_branch = toEigen(branch->getVelocityInLocalPoint(p - branch->getCenterOfMassPosition()));
  // The teeth remove wood only at the kerf's bottom: a blade back in the kerf above it (the branch
  // swung away and back) moves through a cut already made.
  const bool at_bottom = status_.depth_m >= deepest_m_;
  const double u = at_bottom ? (v_blade - v_branch).dot(g.feed_W) : 0.0;
  status_.feed_speed_mps = u;
  const CuttingForces cf = cuttingForces(
      p_.saw, p_.energy, {status_.depth_m, g.diameter_m, std::max(u, 0.0), std::max(omega, 0.0)}, p_.feed_force_ratio);
  const Eigen::Vector3d a = saw_.axis_W();
  const Eigen::Vector3d rim_dir = (omega >= 0.0 ? 1.0 : -1.0) * a.cross(g.feed_W);
  // A blade at rest cuts nothing and is not spun backwards: the wood then only resists the feed.
  // Nor can the wood reverse it within a step: the force is at most what stops it in dt.
  const double stop_N = p_.motor.inertia_kgm2 * std::abs(omega) / (p_.saw.blade_radius_m * dt_s);
  double main_N = std::abs(omega) > kAtRest_radps ? std::min(cf.main_force_N, stop_N) : 0.0;
  if (tree_.bends() && cf.feed_force_N > 0.0) {
    // The teeth's drag follows the wood they cut: on a segment light enough that the wood's
    // resistance stops the relative feed within a step, the feed force the solver applied last step
    // (below its limit) says how much was cut, and the main force is that share of the model's.
    main_N *= std::clamp(feed_applied_N_ / cf.feed_force_N, 0.0, 1.0);
  }
  const bool feed_in_solver = tree_.bends();
  const Eigen::Vector3d on_blade = -main_N * rim_dir - (feed_in_solver ? 0.0 : cf.feed_force_N) * g.feed_W;
  saw_.applyForceAt_W(on_blade, g.contact_W);
  tree_.applyForceAt_W(-on_blade, g.contact_W, segment_);

  // The forming kerf's hold on the blade (kerf_restraint.h): its walls, normal to the blade
  // plane, e k and e c towards where they were cut; sideways along the chord only the wood the
  // rim would cut to move. Once formed, the kerf joint holds it both ways.
  const double e = status_.kerf_engagement;
  if (!kerf_) {
    const KerfRestraint walls = kerfRestraint(e, p_.binding.lateral_stiffness_Npm, p_.kerf);
    const KerfOffset k = kerfOffset();
    const double side_N = sidewaysCuttingForce_N(p_.saw, p_.energy, status_.depth_m, g.diameter_m,
                                                 std::abs(k.v_K_mps.y()), omega, p_.feed_force_ratio);
    const Eigen::Vector3d F_K(
        0.0, feed_in_solver ? 0.0 : -std::copysign(side_N, k.v_K_mps.y()),
        feed_in_solver ? 0.0
                       : -walls.stiffness_Npm * (k.d_K_m.z() - walls_rest_z_m_) - walls.damping_Nspm * k.v_K_mps.z());
    if (feed_in_solver) holdWalls(k, walls.stiffness_Npm, walls.damping_Nspm);
    const Eigen::Vector3d F_W = k.R_WK * F_K;  // on the airframe, at its contact point
    frame.applyForce(toBt(F_W), toBt(k.p_W_m) - frame.getCenterOfMassPosition());
    tree_.applyForceAt_W(-F_W, k.p_W_m, segment_);
    if (feed_in_solver) holdInSolver(g, u > 0.0 ? cf.feed_force_N : 0.0, side_N);
  } else if (feed_in_solver) {
    holdInSolver(g, u > 0.0 ? cf.feed_force_N : 0.0, 0.0);  // sideways the kerf joint holds it
  }
  return cf;
}

void CutEngine::holdInSolver(const Geometry& g, double feed_force_N, double side_force_N) {
  btRigidBody& frame = world_.airframeBody();
  btRigidBody* branch = tree_.segment(segment_);
  const Eigen::Vector3d a = saw_.axis_W();
  const Eigen::Vector3d x = g.feed_W;
  const Eigen::Vector3d y = a.cross(x);
  const btMatrix3x3 basis(x.x(), y.x(), a.x(), x.y(), y.y(), a.y(), x.z(), y.z(), a.z());
  const btTransform row_W(basis, toBt(g.contact_W));
  const btTransform in_frame = frame.getCenterOfMassTransform().inverse() * row_W;
  const btTransform in_branch = branch->getCenterOfMassTransform().inverse() * row_W;
  if (!feed_row_) {
    feed_row_ = std::make_unique<btGeneric6DofSpring2Constraint>(frame, *branch, in_frame, in_branch);
    feed_row_->setLinearLowerLimit(btVector3(1.0, 1.0, 1.0));  // every axis free (lower > upper)
    feed_row_->setLinearUpperLimit(btVector3(-1.0, -1.0, -1.0));
    feed_row_->setAngularLowerLimit(btVector3(1.0, 1.0, 1.0));
    feed_row_->setAngularUpperLimit(btVector3(-1.0, -1.0, -1.0));
    for (int i : {0, 1}) {
      feed_row_->enableMotor(i, true);
      feed_row_->setTargetVelocity(i, 0.0);
    }
    feed_row_->setJointFeedback(&feed_feedback_);
    world_.dynamics().addConstraint(feed_row_.get(), false);  // the bodies keep colliding as they did
  } else {
    feed_row_->setFrames(in_frame, in_branch);
  }
  feed_row_axis_W_ = x;
  feed_feedback_ = btJointFeedback();
  feed_row_->setMaxMotorForce(0, feed_force_N);
  feed_row_->setMaxMotorForce(1, side_force_N);
}

void CutEngine::holdWalls(const KerfOffset& k, double stiffness_Npm, double damping_Nspm) {
  if (!walls_row_) {
    btRigidBody& frame = world_.airframeBody();
    btRigidBody* branch = tree_.segment(segment_);
    const Eigen::Matrix3d R_WF = toEigen(frame.getCenterOfMassTransform().getBasis());
    const Eigen::Matrix3d R_FK = R_WF.transpose() * k.R_WK;
    auto basis = [](const Eigen::Matrix3d& R) {
      return btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
    };
    const btTransform in_frame(basis(R_FK), toBt(contact_B_m_));
    const btTransform in_branch(basis(R_branch_K_), toBt(kerf_origin_branch_m_));
    walls_row_ = std::make_unique<btGeneric6DofSpring2Constraint>(frame, *branch, in_frame, in_branch);
    walls_row_->setLinearLowerLimit(btVector3(1.0, 1.0, 1.0));
    walls_row_->setLinearUpperLimit(btVector3(-1.0, -1.0, -1.0));
    walls_row_->setAngularLowerLimit(btVector3(1.0, 1.0, 1.0));
    walls_row_->setAngularUpperLimit(btVector3(-1.0, -1.0, -1.0));
    walls_row_->enableSpring(2, true);
    world_.dynamics().addConstraint(walls_row_.get(), false);
  }
  // The spring measures the branch's point from the airframe's: minus the offset d_K.
  walls_row_->setStiffness(2, stiffness_Npm, false);
  walls_row_->setDamping(2, damping_Nspm, false);
  walls_row_->setEquilibriumPoint(2, -walls_rest_z_m_);
}

double CutEngine::jamBrake_Nm(const Geometry& g, const CuttingForces& cf) {
  btRigidBody* branch = tree_.segment(segment_);
  const Eigen::Vector3d a = saw_.axis_W();
  const double e = status_.kerf_engagement;
  double brake_Nm = 0.0;
  // Jams: tilt of the blade plane against the kerf, closure of the kerf under the branch's weight.
  // The walls' plane: as cut so far while the kerf forms, fixed once it holds the blade: fixed in
  // the wood, which for a bending branch turns with the segment cut (rigid: held where it was
  // cut, the branch barely turning on its constraint).
  const Eigen::Vector3d walls_W =
      kerf_ && !tree_.bends()
          ? axis_at_engagement_W_
          : Eigen::Vector3d(toEigen(branch->getCenterOfMassTransform().getBasis()) * axis_rest_branch_).normalized();
  status_.tilt_rad = std::acos(std::clamp(std::abs(a.dot(walls_W)), 0.0, 1.0));
  status_.tilt_limit_rad = bindingTiltThreshold_rad(p_.saw, cf.width_m);
  // A wall not yet cut presses on nothing: face friction grows with the kerf as its restraint does.
  brake_Nm += e * bindingFrictionTorque_Nm(p_.saw, p_.binding, status_.tilt_rad, cf.width_m, p_.species.friction_kinetic);
  double moment_Nm = 0.0, closing_Nm = 0.0;
  if (tree_.bends()) {
    // The moment the section carries, from the simulation: the joints' springs about the cut
    // (physics::Tree::sectionMoment_W), the part beyond's weight and whatever else loads it (the
    // blade, the robot through the kerf, its sway). Its part across the axis bends the ligament;
    // compressing the blade's side of the section (the kerf's mouth, towards -feed) closes the kerf.
    const Eigen::Vector3d M_W = tree_.sectionMoment_W(g.along_m);
    const Eigen::Vector3d d_W = tree_.axisDirection_W(segment_);
    const Eigen::Vector3d feed_across = (g.feed_W - g.feed_W.dot(d_W) * d_W).normalized();
    moment_Nm = (M_W - M_W.dot(d_W) * d_W).norm();
    closing_Nm = -M_W.dot(d_W.cross(feed_across));
  } else {
    // Rigid: the static estimate, the weight of the part beyond about the cut.
    const auto [free_mass_kg, free_com_m] = tree_.partBeyond(g.along_m);
    const Eigen::Vector3d com_W = tree_.axisOrigin_W() + free_com_m * tree_.axisDirection_W();
    Eigen::Vector3d lever = com_W - g.cut_centre_W;
    lever.z() = 0.0;  // weight acts down: the horizontal offset is the lever
    moment_Nm = free_mass_kg * p_.gravity_mps2 * lever.norm();
    // The free part's weight on the blade's side of the section closes the kerf, beyond it opens it.
    const Eigen::Vector3d feed_h(g.feed_W.x(), g.feed_W.y(), 0.0);
    closing_Nm = -free_mass_kg * p_.gravity_mps2 * lever.dot(feed_h.normalized());
  }
  status_.kerf_closure_m = kerfClosure_m(g.diameter_m, std::max(status_.depth_m, deepest_m_), closing_Nm, p_.species.moe_Pa);
  const LigamentSection sec = ligamentSection(g.diameter_m, std::max(status_.depth_m, deepest_m_));
  status_.ligament_stress_Pa = sec.section_modulus_m3 > 0.0 ? moment_Nm / sec.section_modulus_m3 : 1e300;
  if (status_.kerf_closure_m >= p_.saw.kerf_m - p_.saw.plate_m) {
    // Gripped by both faces: the clamping force times friction at the rim.
    brake_Nm += e * 2.0 * p_.species.friction_kinetic * p_.binding.lateral_stiffness_Npm *
                (status_.kerf_closure_m - (p_.saw.kerf_m - p_.saw.plate_m)) * p_.saw.blade_radius_m;
  }
  return brake_Nm;
}

void CutEngine::driveMotor(double omega, double brake_Nm, double dt_s) {
  // Current-limited drive; bearing friction and any jam brake oppose the spin.
  const double drive_Nm = motor_on_ ? motor_model_.driveTorque_Nm(std::max(omega, 0.0)) : 0.0;
  status_.motor_torque_Nm = drive_Nm;
  status_.motor_current_A = drive_Nm / p_.motor.torqueConstant_NmpA();
  // Friction brakes, it never drives: within one step it can at most stop the blade.
  const double resist_Nm = std::min(p_.motor.coulomb_Nm + p_.motor.viscous_Nmspr * std::abs(omega) + brake_Nm,
                                    std::abs(drive_Nm) + p_.motor.inertia_kgm2 * std::abs(omega) / dt_s);
  double spin_torque_Nm = drive_Nm;
  if (std::abs(omega) > kAtRest_radps) {
    spin_torque_Nm -= std::copysign(resist_Nm, omega);
  } else if (std::abs(drive_Nm) <= resist_Nm) {
    spin_torque_Nm = 0.0;  // friction holds a blade at rest
  } else {
    spin_torque_Nm -= std::copysign(resist_Nm, drive_Nm);
  }
  saw_.applySpinTorque(spin_torque_Nm);
}

void CutEngine::beforeStep(double /*t_s*/, double dt_s) {
  feed_applied_N_ = feed_row_ ? std::abs(toEigen(feed_feedback_.m_appliedForceBodyA).dot(feed_row_axis_W_)) : 0.0;
  // Contact as Bullet's step sees it: the poses the step starts from (its collision detection runs
  // before it moves the bodies).
  const Geometry g = measure();
  contact_at_step_start_ = !tree_.separated() && bladeTouchesWoodAt(g.segment);
  // A chain at rest wakes before the blade reaches it (kWakeReach_m from the bark).
  if (g.valid && g.depth_m > -kWakeReach_m) tree_.wake();
  const double omega = saw_.speed_radps();
  status_.blade_speed_radps = omega;
  if (g.valid) status_.diameter_m = g.diameter_m;  // kept after separation: the cut's diameter
  status_.depth_m = g.valid ? std::clamp(g.depth_m, 0.0, g.diameter_m) : 0.0;

  // ---- cutting forces and jams while the blade is in the wood
  CuttingForces cf{};
  double brake_Nm = 0.0;
  if (status_.engaged && g.valid && status_.depth_m > 0.0) {
    cf = applyCuttingForces(g, omega, dt_s);
    brake_Nm = jamBrake_Nm(g, cf);
  } else {
    if (feed_row_) {
      feed_row_->setMaxMotorForce(0, 0.0);
      feed_row_->setMaxMotorForce(1, 0.0);
    }
    status_.feed_speed_mps = 0.0;
    status_.tilt_rad = 0.0;
    status_.tilt_limit_rad = 0.0;
    status_.kerf_closure_m = 0.0;
    status_.ligament_stress_Pa = 0.0;
  }
  status_.width_m = cf.width_m;
  status_.main_force_N = cf.main_force_N;
  status_.feed_force_N = cf.feed_force_N;
  status_.power_W = cf.power_W;
  status_.brake_Nm = brake_Nm;
  status_.peak_main_force_N = std::max(status_.peak_main_force_N, cf.main_force_N);

  // ---- the motor
  driveMotor(omega, brake_Nm, dt_s);
}

void CutEngine::afterStep(double t_s) {
  if (blade_in_kerf_ && !saw_.touches(*tree_.stump())) {
    tree_.stump()->setIgnoreCollisionCheck(&saw_.body(), false);
    blade_in_kerf_ = false;
  }
  const double omega = saw_.speed_radps();
  status_.blade_speed_radps = omega;
  const Geometry g = measure();
  btRigidBody* branch = tree_.segment(g.segment);
  status_.contact = branch != nullptr && contact_at_step_start_;

  if (!status_.engaged && status_.contact && g.valid && g.depth_m > 0.0 && status_.failure == CutFailure::None &&
      !status_.separated()) {
    engage(g, t_s);
  }
  const double deepest_before_m = deepest_m_;
  if (status_.engaged) {
    if (!status_.min_blade_speed_radps || omega < *status_.min_blade_speed_radps) status_.min_blade_speed_radps = omega;
    if (!g.valid || g.depth_m <= 0.0) {
      release(/*keep_kerf=*/true);  // backed out: the kerf stays in the branch
    } else if (!status_.separated()) {
      // The kerf deepens: its new layer of wall is cut where the blade is now (the walls' rest
      // pose matters only while the kerf forms; the joint holds the blade after).
      const double depth = std::clamp(g.depth_m, 0.0, g.diameter_m);
      if (depth >= deepest_m_) {
        const double off = offsetFromKerfPlane_m();
        kerf_band_m_ = {std::min(kerf_band_m_[0], off), std::max(kerf_band_m_[1], off)};
      }
      if (depth > deepest_m_ && kerf_) {
        deepest_m_ = depth;
      } else if (depth > deepest_m_) {
        const double s_e = p_.saw.kerf_engagement_depth_m;
        const KerfOffset k = kerfOffset();
        walls_rest_z_m_ = kerfRestPosition(walls_rest_z_m_, deepest_m_, depth, k.d_K_m.z(), s_e);
        const Eigen::Vector3d axis_branch =
            toEigen(branch->getCenterOfMassTransform().getBasis()).transpose() * saw_.axis_W();
        for (int i = 0; i < 3; ++i) {
          axis_rest_branch_[i] = kerfRestPosition(axis_rest_branch_[i], deepest_m_, depth, axis_branch[i], s_e);
        }
        deepest_m_ = depth;
        status_.kerf_engagement = kerfEngagement(p_.saw, deepest_m_);
        if (status_.kerf_engagement >= 1.0) lockKerf(g);
      }
    }
    // The kerf's advance rate, averaged over a revolution of the blade (first order, 2 pi / omega).
    const double dt_s = world_.dt_s();
    const double rate_mps = status_.engaged ? std::max(deepest_m_ - deepest_before_m, 0.0) / dt_s : 0.0;
    const double rev_s = omega > kAtRest_radps ? 2.0 * std::numbers::pi / omega : dt_s;
    advance_rate_mps_ += std::min(dt_s / rev_s, 1.0) * (rate_mps - advance_rate_mps_);
    if (!status_.engaged) {
      // released above
    } else if (!status_.separated()) {
      const double depth = std::max(std::clamp(g.depth_m, 0.0, g.diameter_m), deepest_m_);  // as cut
      const bool through = depth >= kThroughFraction * g.diameter_m;
      // A moment that opens the kerf breaks the ligament in bending; one that closes it presses the
      // cut faces together (they carry the compression), and what it threatens is a pinch.
      const bool opening = status_.kerf_closure_m <= 0.0;
      const bool snapped = !through && opening && status_.ligament_stress_Pa >= p_.snap_kn * p_.species.mor_Pa;
      if ((through || snapped) && status_.failure == CutFailure::None) {
        status_.separation = through ? Separation::CutThrough : Separation::Snapped;
        status_.separation_s = t_s;
        release();
        tree_.separate(g.cut_centre_W, saw_.axis_W());
        // The blade sits in the kerf it cut, the stump's new face at the cut plane: it cannot be
        // pushed out by wood that is not there. Their contact waits until the blade is clear of the
        // stump (Bullet would otherwise resolve the overlap of a plate in its own kerf as a
        // penetration, a kick that grows with the physics rate).
        if (btRigidBody* stump = tree_.stump()) {
          stump->setIgnoreCollisionCheck(&saw_.body(), true);
          blade_in_kerf_ = true;
        }
      } else if (status_.failure == CutFailure::None && depth >= p_.saw.depthCapacity_m() - kHousingReach_m &&
                 std::ranges::any_of(woodAt(g.segment), [&](const btRigidBody* b) { return saw_.housingTouches(*b); })) {
        fail(CutFailure::DepthLimit, t_s);  // the flange/housing meets the wood: the feed stops here
      } else if (status_.failure == CutFailure::None) {
        const double noload = p_.motor.noLoadSpeed_radps();
        JamState js{status_.tilt_rad, status_.width_m, 0.0, status_.kerf_closure_m,
                    motor_on_ && omega < p_.motor.stall_fraction * noload, status_.kerf_engagement};
        // The gullet fills over a tooth's pass through the wood: what overloads it is the kerf's
        // advance per tooth held over a revolution, not one step's bite of a branch swinging in.
        js.feed_per_tooth_m = omega > 0.0 ? chipThickness_m(advance_rate_mps_, p_.saw.teeth, omega) : 0.0;
        const CutFailure f = assess(p_.saw, p_.limits, js);
        if (f != CutFailure::None) fail(f, t_s);
      }
    }
  }

  // ---- saw state for telemetry
  const double noload = p_.motor.noLoadSpeed_radps();
  if (status_.failure != CutFailure::None) {
    status_.saw_state = status_.engaged ? SawState::Jammed : SawState::Stalled;
  } else if (!motor_on_) {
    status_.saw_state = omega > kAtRest_radps ? SawState::Coasting : SawState::Off;
  } else if (status_.engaged) {
    status_.saw_state = SawState::Cutting;
  } else {
    status_.saw_state = omega < 0.9 * noload ? SawState::SpinUp : SawState::Running;
  }
}

}  // namespace skyprune::cutting
