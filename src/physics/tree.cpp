#include "physics/tree.h"

#include "assets/procedural_mesh.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/ConstraintSolver/btGeneric6DofSpring2Constraint.h>

#include <algorithm>

#include <cmath>
#include <filesystem>

namespace skyprune::physics {

namespace {
btVector3 toBt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d toEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btTransform toBt(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  btTransform out;
  out.setOrigin(toBt(T.translation()));
  out.setRotation(btQuaternion(q.x(), q.y(), q.z(), q.w()));
  return out;
}
Eigen::Isometry3d toEigen(const btTransform& T) {
  const btQuaternion q = T.getRotation();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
  out.translation() = toEigen(T.getOrigin());
  return out;
}
/// Air at sea level (ISA), kg/m^3.
constexpr double kAirDensity_kgpm3 = 1.225;
/// Drag coefficient of a circular cylinder in cross-flow at Reynolds numbers 1e4 to 2e5 (a 45 mm
/// branch in 3 to 60 m/s of wind), about 1.2 (F. M. White, Fluid Mechanics: a circular cylinder's
/// drag against Reynolds number).
constexpr double kCylinderDrag = 1.2;
/// The chain's highest mode times the physics step, at most (see Tree::buildChain).
constexpr double kMaxModeStep = 1.0;
/// Inertia of a slender rod of length L (and radius r) about its centre, axis z.
Eigen::Vector3d rodInertia(double mass_kg, double length_m, double radius_m) {
  const double perp = mass_kg * (length_m * length_m / 12.0 + radius_m * radius_m / 4.0);
  return {perp, perp, 0.5 * mass_kg * radius_m * radius_m};
}
assets::MeshPart transformed(const assets::MeshPart& m, const Eigen::Isometry3d& T) {
  assets::MeshPart out = m;
  for (Eigen::Vector3d& v : out.vertices_m) v = T * v;
  return out;
}
/// Takes b out of the world and puts it back as a static body at rest where it is: wood that waits
/// (a frozen chain, a settled piece). It meets the airframe and other wood, not the blade (the cut
/// model's) or other static bodies.
void makeStatic(btDiscreteDynamicsWorld& world, btRigidBody& b) {
  world.removeRigidBody(&b);
  b.setLinearVelocity(btVector3(0.0, 0.0, 0.0));
  b.setAngularVelocity(btVector3(0.0, 0.0, 0.0));
  b.setMassProps(0.0, btVector3(0.0, 0.0, 0.0));
  b.setCollisionFlags(b.getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
  b.updateInertiaTensor();
  world.addRigidBody(&b, collision::kBranch, collision::kAll ^ collision::kBlade ^ collision::kStatic);
}

/// The reverse: b back in the world as dynamic wood of the given mass and principal inertia.
void makeDynamic(btDiscreteDynamicsWorld& world, btRigidBody& b, double mass_kg, const btVector3& inertia) {
  world.removeRigidBody(&b);
  b.setCollisionFlags(b.getCollisionFlags() & ~btCollisionObject::CF_STATIC_OBJECT);
  b.setMassProps(mass_kg, inertia);
  b.updateInertiaTensor();
  world.addRigidBody(&b, collision::kBranch, collision::kAll ^ collision::kBlade);
}

}  // namespace

Tree::Tree(World& world, const TreeParams& p) : world_(world), p_(p) {
  std::filesystem::create_directories(p.mesh_dir);
  // Branch frame: base at the origin, +z along the branch, leaning about +y.
  branch_frame_W_ = Eigen::Isometry3d::Identity();
  branch_frame_W_.translation() = p.base_W_m;
  branch_frame_W_.linear() = Eigen::AngleAxisd(p.lean_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // A heading other than 0 turns the limb and the lean about +z (kept apart so that the default
  // computes exactly as it always has).
  const bool turned = p.yaw_rad != 0.0;
  const Eigen::Matrix3d R_yaw = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  if (turned) branch_frame_W_.linear() = R_yaw * branch_frame_W_.linear();

  // ---- static trunk and limb, written and read back as one OBJ
  const Eigen::Vector3d trunk_offset = turned ? Eigen::Vector3d(R_yaw * Eigen::Vector3d(p.trunk_offset_m, 0.0, 0.0))
                                              : Eigen::Vector3d(p.trunk_offset_m, 0.0, 0.0);
  const Eigen::Vector3d trunk_base = turned ? Eigen::Vector3d(p.base_W_m.x() + trunk_offset.x(),
                                                              p.base_W_m.y() + trunk_offset.y(), 0.0)
                                            : Eigen::Vector3d(p.base_W_m.x() + p.trunk_offset_m, p.base_W_m.y(), 0.0);
  const double trunk_top_z = p.trunk_top_z_m.value_or(p.base_W_m.z() + 1.5);
  std::vector<assets::MeshPart> tree_parts;
  if (p.trunk != TreeParams::Trunk::None) {
    tree_parts.push_back(assets::frustumMesh("trunk", trunk_base,
                                             Eigen::Vector3d(trunk_base.x(), trunk_base.y(), trunk_top_z),
                                             p.trunk_diameter_m / 2.0, p.trunk_diameter_m / 3.0, 20));
  }
  tree_parts.push_back(assets::frustumMesh(
      "limb", p.base_W_m - Eigen::Vector3d(0.0, 0.0, p.limb_diameter_m / 2.0),
      Eigen::Vector3d(trunk_base.x(), trunk_base.y(), p.base_W_m.z() - p.limb_diameter_m / 2.0),
      p.limb_diameter_m / 2.0, p.limb_diameter_m / 2.0, 16));
  const std::string tree_path = (std::filesystem::path(p.mesh_dir) / "tree.obj").string();
  tree_mesh_path_ = tree_path;
  assets::writeObj(tree_path, tree_parts,
                   p.trunk == TreeParams::Trunk::None ? "skyprune tree: limb, world frame, metres"
                                                      : "skyprune tree: trunk and limb, world frame, metres");
  const std::vector<assets::MeshPart> static_parts = assets::loadMeshFile(tree_path);
  if (p.trunk == TreeParams::Trunk::Shared) {
    // The trunk first in the file, the limb after it: two static bodies, the trunk of no tree part.
    trunk_storage_.shape = makeConvexHullCompound({static_parts.front()});
    trunk_body_ = makeBody(trunk_storage_, assets::MeshPart{}, Eigen::Isometry3d::Identity(), 0.0,
                           Eigen::Vector3d::Zero(), collision::kStatic, collision::kAll ^ collision::kStatic, true, -1);
    static_tree_.shape = makeConvexHullCompound({static_parts.begin() + 1, static_parts.end()});
  } else {
    static_tree_.shape = makeConvexHullCompound(static_parts);
  }
  static_body_ = makeBody(static_tree_, assets::MeshPart{}, Eigen::Isometry3d::Identity(), 0.0, Eigen::Vector3d::Zero(),
                          collision::kStatic, collision::kAll ^ collision::kStatic, true);

  // ---- the branch: generated (tapered cylinder) or the scenario's mesh, in the branch frame
  if (!p.branch_mesh_path.empty()) {
    branch_mesh_path_ = p.branch_mesh_path;
  } else {
    branch_mesh_path_ = (std::filesystem::path(p.mesh_dir) / "branch.obj").string();
    assets::writeObj(branch_mesh_path_,
                     {assets::frustumMesh("branch", Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, p.branch_length_m),
                                          p.branch_diameter_m / 2.0, p.branch_tip_diameter_m / 2.0, 20)},
                     "skyprune branch: branch frame (base at origin, axis +z), metres");
  }
  const std::vector<assets::MeshPart> loaded = assets::loadMeshFile(branch_mesh_path_);
  branch_mesh_local_ = loaded.front();
  for (std::size_t i = 1; i < loaded.size(); ++i) {  // merge all parts into one mesh
    const auto base = static_cast<unsigned>(branch_mesh_local_.vertices_m.size());
    branch_mesh_local_.vertices_m.insert(branch_mesh_local_.vertices_m.end(), loaded[i].vertices_m.begin(),
                                         loaded[i].vertices_m.end());
    for (unsigned idx : loaded[i].indices) branch_mesh_local_.indices.push_back(base + idx);
  }
  if (p.bending) {
    buildChain();
  } else {
    buildRigid();
  }
}

void Tree::buildRigid() {
  Segment seg;
  seg.com_local = Eigen::Vector3d(0.0, 0.0, p_.branch_com_fraction * p_.branch_length_m);
  seg.mesh_path = branch_mesh_path_;
  Eigen::Isometry3d com_W = branch_frame_W_ * Eigen::Translation3d(seg.com_local);
  const assets::MeshPart mesh = transformed(branch_mesh_local_, Eigen::Isometry3d(Eigen::Translation3d(-seg.com_local)));
  cut_segment_ = 0;
  if (p_.static_until_woken) {
    // Static where it hangs, paired with no other static body (as a frozen chain's segment).
    seg.body = makeBody(seg.storage, mesh, com_W, 0.0, Eigen::Vector3d::Zero(), collision::kBranch,
                        collision::kAll ^ collision::kBlade ^ collision::kStatic, true);
    segments_.push_back(std::move(seg));
    resting_ = true;
    return;
  }
  seg.body = makeBody(seg.storage, mesh, com_W, p_.branch_mass_kg,
                      rodInertia(p_.branch_mass_kg, p_.branch_length_m, p_.branch_diameter_m / 2.0),
                      collision::kBranch, collision::kAll ^ collision::kBlade, true);
  segments_.push_back(std::move(seg));
  holdRigid();
}

void Tree::holdRigid() {
  // Held to the limb at its base.
  btRigidBody& body = *segments_.front().body;
  btTransform in_branch;
  in_branch.setIdentity();
  in_branch.setOrigin(toBt(-segments_.front().com_local));
  btTransform in_static;
  in_static.setIdentity();
  in_static.setOrigin(toBt(p_.base_W_m));
  in_static.setRotation(toBt(branch_frame_W_).getRotation());
  joints_.push_back(std::make_unique<btFixedConstraint>(body, *static_body_, in_branch, in_static));
  world_.dynamics().addConstraint(joints_.back().get(), true);
}

void Tree::buildChain() {
  const TaperedBeam beam = taperedBeam(p_.branch_length_m, p_.branch_diameter_m, p_.branch_tip_diameter_m, p_.moe_Pa,
                                       p_.branch_mass_kg, p_.branch_com_fraction);
  // The springs are explicit (applied before each step, integrated with Bullet's semi-implicit
  // Euler), stable while the chain's highest mode keeps omega_max dt < 2. Bullet's soft joint rows
  // cannot stand in for an implicit spring: its solver iterates lambda <- rhs - cfm lambda - ...,
  // which diverges at the cfm = 1 / (D dt^2 k) > 1 these joints would need. So the chain has the
  // most segments, up to TreeParams::segments, that keep omega_max dt <= kMaxModeStep (half the
  // limit; omega_max grows as the segment count squared).
  const double dt_s = world_.dt_s();
  for (int n = p_.segments; n >= 1; --n) {
    chain_ = discretize(beam, n, p_.joint_at_m);
    const Eigen::VectorXd w = naturalFrequencies_radps(chain_);
    if (w(w.size() - 1) * dt_s <= kMaxModeStep || n == 1) break;
  }
  const std::size_t n = chain_.joints.size();

  // Start in the static equilibrium of the linear model under the weight across the axis, so that
  // the branch starts at rest (and may sleep) instead of ringing from a straight start.
  const Eigen::Vector3d d_W = branch_frame_W_.linear().col(2);
  const Eigen::Vector3d g_W(0.0, 0.0, -world_.dynamics().getGravity().length());
  const Eigen::Vector3d across = d_W.cross(g_W);
  const double g_across = across.norm();
  const Eigen::Vector3d bend_axis_W = g_across > 1e-9 ? Eigen::Vector3d(across / g_across) : Eigen::Vector3d::UnitY();
  const Eigen::VectorXd phi = staticRotations_rad(chain_, 0.0, g_across);

  // The fixed root [0, x_0]: part of the limb.
  const auto meshBetween = [&](double z0, double z1) {
    assets::MeshPart m = branch_mesh_local_;
    if (z0 > 0.0) m = assets::splitByPlane(m, Eigen::Vector3d(0.0, 0.0, z0), Eigen::Vector3d::UnitZ()).above;
    if (z1 < p_.branch_length_m) m = assets::splitByPlane(m, Eigen::Vector3d(0.0, 0.0, z1), Eigen::Vector3d::UnitZ()).below;
    return m;
  };
  const assets::MeshPart root_mesh = meshBetween(0.0, chain_.joints.front().at_m);
  root_mesh_path_ = (std::filesystem::path(p_.mesh_dir) / "branch_root.obj").string();
  assets::writeObj(root_mesh_path_, {root_mesh}, "skyprune branch root (held with the limb): branch frame, metres");
  // Wood like the segments (the blade cuts it, it does not collide with it), held like the limb.
  root_ = makeBody(root_storage_, assets::loadMeshFile(root_mesh_path_).front(), branch_frame_W_, 0.0,
                   Eigen::Vector3d::Zero(), collision::kBranch, collision::kAll ^ collision::kBlade ^ collision::kStatic,
                   true);

  Eigen::Isometry3d T_W_mat = branch_frame_W_;  // the material frame of the body before the joint
  double turned_rad = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const ChainSegment& cs = chain_.segments[j];
    // Segment j turns about the joint by the rotations of every joint up to it.
    const Eigen::Vector3d p_joint_W = T_W_mat * Eigen::Vector3d(0.0, 0.0, chain_.joints[j].at_m);
    turned_rad += phi(static_cast<Eigen::Index>(j));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(turned_rad, bend_axis_W).toRotationMatrix() * branch_frame_W_.linear();
    T.translation() = p_joint_W - T.linear() * Eigen::Vector3d(0.0, 0.0, chain_.joints[j].at_m);

    Segment seg;
    seg.com_local = Eigen::Vector3d(0.0, 0.0, cs.com_m);
    const assets::MeshPart mesh = meshBetween(cs.start_m, cs.end_m);
    seg.mesh_path = (std::filesystem::path(p_.mesh_dir) / ("branch_segment" + std::to_string(j) + ".obj")).string();
    assets::writeObj(seg.mesh_path, {mesh}, "skyprune branch segment: branch frame, metres");
    seg.body = makeBody(seg.storage,
                        transformed(assets::loadMeshFile(seg.mesh_path).front(),
                                    Eigen::Isometry3d(Eigen::Translation3d(-seg.com_local))),
                        T * Eigen::Translation3d(seg.com_local), cs.mass_kg,
                        Eigen::Vector3d(cs.inertia_perp_kgm2, cs.inertia_perp_kgm2, cs.inertia_axial_kgm2),
                        collision::kBranch, collision::kAll ^ collision::kBlade, true);
    seg.body->forceActivationState(ACTIVE_TAG);
    seg.body->setSleepingThresholds(p_.sleep_linear_mps, p_.sleep_angular_radps);

    // The joint: no relative translation, no twist; bending free for the spring (applyBending).
    btRigidBody& before = j == 0 ? *root_ : *segments_.back().body;
    btTransform joint_W = toBt(T);
    joint_W.setOrigin(toBt(p_joint_W));
    auto joint = std::make_unique<btGeneric6DofSpring2Constraint>(
        before, *seg.body, before.getCenterOfMassTransform().inverse() * joint_W,
        seg.body->getCenterOfMassTransform().inverse() * joint_W);
    joint->setLinearLowerLimit(btVector3(0.0, 0.0, 0.0));
    joint->setLinearUpperLimit(btVector3(0.0, 0.0, 0.0));
    joint->setAngularLowerLimit(btVector3(1.0, 1.0, 0.0));  // x, y free (lower > upper), z locked
    joint->setAngularUpperLimit(btVector3(-1.0, -1.0, 0.0));
    world_.dynamics().addConstraint(joint.get(), true);
    joints_.push_back(std::move(joint));
    segments_.push_back(std::move(seg));
    T_W_mat = T;
  }
  // Mass-proportional damping at the first mode's ratio: velocities decay as exp(-alpha t), with
  // alpha = 2 zeta omega_1 (Rayleigh damping, alpha M: the first mode gets zeta, higher modes less).
  // Bullet applies v *= (1 - d)^dt, so d = 1 - exp(-alpha).
  const double omega1 = naturalFrequencies_radps(chain_)(0);
  const double d = 1.0 - std::exp(-2.0 * p_.damping_ratio * omega1);
  for (Segment& seg : segments_) seg.body->setDamping(d, d);
  cut_segment_ = p_.joint_at_m ? segmentAt(*p_.joint_at_m) : 0;
  before_step_id_ = world_.addBeforeStep([this] { applyBending(); });
  freeze();  // at rest in its sag until something touches it
}

Tree::~Tree() {
  if (before_step_id_ >= 0) world_.removeBeforeStep(before_step_id_);
  removeBranchBodies();
  for (btRigidBody* b : {free_.get(), stump_.get(), static_body_.get(), trunk_body_.get()}) {
    if (b != nullptr) world_.dynamics().removeRigidBody(b);
  }
}

void Tree::removeBranchBodies() {
  if (separated_) return;
  if (!frozen_) {
    for (auto it = joints_.rbegin(); it != joints_.rend(); ++it) world_.dynamics().removeConstraint(it->get());
  }
  for (auto it = segments_.rbegin(); it != segments_.rend(); ++it) world_.dynamics().removeRigidBody(it->body.get());
  if (root_) world_.dynamics().removeRigidBody(root_.get());
}

std::unique_ptr<btRigidBody> Tree::makeBody(Body& storage, const assets::MeshPart& mesh_local,
                                            const Eigen::Isometry3d& pose_W, double mass_kg,
                                            const Eigen::Vector3d& inertia, int group, int mask, bool held) {
  return makeBody(storage, mesh_local, pose_W, mass_kg, inertia, group, mask, held, p_.tree_index);
}

std::unique_ptr<btRigidBody> Tree::makeBody(Body& storage, const assets::MeshPart& mesh_local,
                                            const Eigen::Isometry3d& pose_W, double mass_kg,
                                            const Eigen::Vector3d& inertia, int group, int mask, bool held,
                                            int tree_part) {
  if (!mesh_local.vertices_m.empty()) storage.shape = makeConvexHullCompound({mesh_local});
  storage.motion = std::make_unique<btDefaultMotionState>(toBt(pose_W));
  btRigidBody::btRigidBodyConstructionInfo info(mass_kg, storage.motion.get(), storage.shape.compound.get(), toBt(inertia));
  info.m_friction = p_.friction;
  info.m_restitution = 0.1;
  auto body = std::make_unique<btRigidBody>(info);
  if (mass_kg > 0.0) body->setActivationState(DISABLE_DEACTIVATION);
  if (tree_part >= 0) setTreePart(*body, tree_part, held);
  world_.dynamics().addRigidBody(body.get(), group, mask);
  return body;
}

int Tree::segmentAt(double along_m) const {
  if (!p_.bending) return 0;
  int i = 0;
  while (i + 1 < static_cast<int>(chain_.segments.size()) && along_m >= chain_.segments[static_cast<std::size_t>(i) + 1].start_m) ++i;
  return i;
}

Eigen::Isometry3d Tree::materialFrame_W(int segment) const {
  const Segment& s = segments_[static_cast<std::size_t>(segment)];
  return toEigen(s.body->getCenterOfMassTransform()) * Eigen::Translation3d(-s.com_local);
}

Eigen::Vector3d Tree::axisOrigin_W(int segment) const {
  if (separated_ || !p_.bending) return branch_frame_W_.translation();
  return materialFrame_W(segment).translation();
}

Eigen::Vector3d Tree::axisDirection_W(int segment) const {
  if (separated_) return branch_frame_W_.linear().col(2);
  // Rigid: the branch bends nothing but follows its body; read the current pose.
  return materialFrame_W(segment).linear().col(2);
}

Eigen::Vector3d Tree::jointMoment_W(std::size_t j) const {
  const btRigidBody& before = j == 0 ? *root_ : *segments_[j - 1].body;
  const btRigidBody& after = *segments_[j].body;
  const btQuaternion qa = before.getOrientation(), qb = after.getOrientation();
  // Both bodies carry the branch frame's axes (unbent: the same rotation), so the relative rotation
  // in the body before is the joint's bending; its rotation vector's x and y are the bending angles.
  const btQuaternion q_rel = qa.inverse() * qb;
  const Eigen::Quaterniond q(q_rel.w(), q_rel.x(), q_rel.y(), q_rel.z());
  const Eigen::AngleAxisd aa(q.w() < 0.0 ? Eigen::Quaterniond(-q.coeffs()) : q);
  const Eigen::Vector3d r = aa.angle() * aa.axis();
  const Eigen::Vector3d bend_before(r.x(), r.y(), 0.0);
  const Eigen::Quaterniond qa_e(qa.w(), qa.x(), qa.y(), qa.z());
  // The spring turns the part beyond back by -k r; on the part before it acts +k r.
  return qa_e * (chain_.joints[j].stiffness_Nmprad * bend_before);
}

void Tree::applyBending() {
  if (separated_) return;
  const double t_s = static_cast<double>(steps_++) * world_.dt_s();
  if (frozen_) {
    const bool gusting = p_.has_wind && !p_.wind.gust_amplitude_W_mps.isZero();
    if (!gusting && !touchedWhileFrozen()) return;
    thaw();
  } else if (std::ranges::none_of(segments_, [](const Segment& s) { return s.body->isActive(); })) {
    freeze();  // Bullet let the whole chain sleep: at rest, nothing near it moving
    return;
  }
  if (p_.has_wind) {
    // Drag across each segment: 1/2 rho C_d d l |v| v, v the air's velocity relative to the
    // segment's CoM across its axis (a cylinder in cross-flow). A gusting wind keeps the branch
    // awake; a steady one lets it settle where the drag holds it, and sleep.
    const Eigen::Vector3d wind_W = p_.wind.at(t_s);
    const bool gusting = !p_.wind.gust_amplitude_W_mps.isZero();
    for (std::size_t j = 0; j < segments_.size(); ++j) {
      btRigidBody& body = *segments_[j].body;
      if (gusting) body.activate(true);
      if (!body.isActive()) continue;
      const ChainSegment& cs = chain_.segments[j];
      const Eigen::Vector3d a = materialFrame_W(static_cast<int>(j)).linear().col(2);
      Eigen::Vector3d v = wind_W - toEigen(body.getLinearVelocity());
      v -= v.dot(a) * a;
      const double d_m = 0.5 * (diameterAt_m(cs.start_m) + diameterAt_m(cs.end_m));
      const Eigen::Vector3d F = 0.5 * kAirDensity_kgpm3 * kCylinderDrag * d_m * (cs.end_m - cs.start_m) * v.norm() * v;
      body.applyCentralForce(toBt(F));
    }
  }
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    btRigidBody& after = *segments_[j].body;
    if (!after.isActive()) continue;  // the chain sleeps as one island
    const btVector3 M = toBt(jointMoment_W(j));
    after.applyTorque(-M);
    if (j > 0) segments_[j - 1].body->applyTorque(M);
  }
}

Eigen::Vector3d Tree::sectionMoment_W(double along_m) const {
  const int i = segmentAt(along_m);
  const auto ui = static_cast<std::size_t>(i);
  const ChainSegment& s = chain_.segments[ui];
  const Eigen::Vector3d m0 = jointMoment_W(ui);
  const Eigen::Vector3d m1 = ui + 1 < joints_.size() ? jointMoment_W(ui + 1) : Eigen::Vector3d::Zero();
  const double f = std::clamp((along_m - s.start_m) / (s.end_m - s.start_m), 0.0, 1.0);
  return (1.0 - f) * m0 + f * m1;
}

void Tree::wake() {
  if (separated_) return;
  if (resting_) {
    // The rigid branch becomes the dynamic body on its fixed joint that it is from the start
    // otherwise, at rest where it hung (the joint's frames are those it would have been built with).
    btRigidBody& b = *segments_.front().body;
    b.setLinearVelocity(btVector3(0.0, 0.0, 0.0));
    b.setAngularVelocity(btVector3(0.0, 0.0, 0.0));
    makeDynamic(world_.dynamics(), b, p_.branch_mass_kg,
                toBt(rodInertia(p_.branch_mass_kg, p_.branch_length_m, p_.branch_diameter_m / 2.0)));
    b.forceActivationState(DISABLE_DEACTIVATION);
    resting_ = false;
    holdRigid();
    return;
  }
  if (!p_.bending) return;
  if (frozen_) thaw();
  for (Segment& s : segments_) s.body->activate(true);
}

void Tree::freeze() {
  if (frozen_ || separated_) return;
  for (auto it = joints_.rbegin(); it != joints_.rend(); ++it) world_.dynamics().removeConstraint(it->get());
  for (Segment& s : segments_) makeStatic(world_.dynamics(), *s.body);
  frozen_ = true;
}

void Tree::thaw() {
  if (!frozen_ || separated_) return;
  for (std::size_t j = 0; j < segments_.size(); ++j) {
    btRigidBody& b = *segments_[j].body;
    const ChainSegment& cs = chain_.segments[j];
    makeDynamic(world_.dynamics(), b, cs.mass_kg, btVector3(cs.inertia_perp_kgm2, cs.inertia_perp_kgm2, cs.inertia_axial_kgm2));
    b.forceActivationState(ACTIVE_TAG);
    b.setDeactivationTime(0.0);
  }
  for (auto& joint : joints_) world_.dynamics().addConstraint(joint.get(), true);
  frozen_ = false;
}

bool Tree::touchedWhileFrozen() const {
  btDispatcher& dispatcher = *world_.dynamics().getDispatcher();
  const int n = dispatcher.getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = dispatcher.getManifoldByIndexInternal(i);
    const btCollisionObject* a = m->getBody0();
    const btCollisionObject* b = m->getBody1();
    const bool a_ours = std::ranges::any_of(segments_, [&](const Segment& s) { return s.body.get() == a; });
    const bool b_ours = std::ranges::any_of(segments_, [&](const Segment& s) { return s.body.get() == b; });
    if (a_ours == b_ours) continue;
    const btCollisionObject* other = a_ours ? b : a;
    if (other->isStaticOrKinematicObject()) continue;
    for (int c = 0; c < m->getNumContacts(); ++c) {
      if (m->getContactPoint(c).getDistance() < 0.0) return true;
    }
  }
  return false;
}

double Tree::diameterAt_m(double along_m) const {
  const double f = std::clamp(along_m / p_.branch_length_m, 0.0, 1.0);
  return p_.branch_diameter_m + f * (p_.branch_tip_diameter_m - p_.branch_diameter_m);
}

std::pair<double, double> Tree::partBeyond(double along_m) const {
  // Mass spread so that the whole branch has its CoM at com_fraction * L: a linear density
  // lambda(x) = a + b x on [0, L] fitted to that CoM (laterals included, as in the allometry).
  const double L = p_.branch_length_m, m = p_.branch_mass_kg, c = p_.branch_com_fraction;
  // Integral of lambda = m, of x lambda = c L m: a L + b L^2/2 = m, a L^2/2 + b L^3/3 = c L m.
  const double b = (c - 0.5) * m * 12.0 / (L * L);
  const double a = m / L - b * L / 2.0;
  const double x0 = std::clamp(along_m, 0.0, L);
  const double mass = a * (L - x0) + b * (L * L - x0 * x0) / 2.0;
  const double moment = a * (L * L - x0 * x0) / 2.0 + b * (L * L * L - x0 * x0 * x0) / 3.0;
  return {std::max(mass, 0.0), mass > 0.0 ? moment / mass : x0};
}

void Tree::applyForceAt_W(const Eigen::Vector3d& force_W_N, const Eigen::Vector3d& point_W_m, int segment) {
  if (separated_) return;
  btRigidBody& body = *segments_[static_cast<std::size_t>(segment)].body;
  if (resting_ || (p_.bending && (frozen_ || !body.isActive()))) wake();  // a force on a resting body would be lost
  body.applyForce(toBt(force_W_N), toBt(point_W_m) - body.getCenterOfMassPosition());
}

void Tree::separate(const Eigen::Vector3d& point_W_m, const Eigen::Vector3d& normal_W) {
  if (separated_) return;
  // The segment holding the cut; the free piece leaves in its frame.
  const int k = p_.bending ? segmentAt((materialFrame_W(cut_segment_).inverse() * point_W_m).z()) : 0;
  const Segment& cut = segments_[static_cast<std::size_t>(k)];
  const Eigen::Isometry3d T_W_com = toEigen(cut.body->getCenterOfMassTransform());
  const Eigen::Isometry3d T_W_branch = T_W_com * Eigen::Translation3d(-cut.com_local);
  const btVector3 v = cut.body->getLinearVelocity(), w = cut.body->getAngularVelocity();
  const Eigen::Isometry3d stump_frame_before = k > 0 ? materialFrame_W(k - 1) : branch_frame_W_;
  removeBranchBodies();
  separated_ = true;

  // Split in the branch frame; the normal points towards the tip side.
  const Eigen::Vector3d p_local = T_W_branch.inverse() * point_W_m;
  Eigen::Vector3d n_local = T_W_branch.linear().transpose() * normal_W;
  if (n_local.z() < 0.0) n_local = -n_local;
  const assets::SplitMesh split = assets::splitByPlane(branch_mesh_local_, p_local, n_local.normalized());
  stump_mesh_path_ = (std::filesystem::path(p_.mesh_dir) / "branch_stump.obj").string();
  free_mesh_path_ = (std::filesystem::path(p_.mesh_dir) / "branch_free.obj").string();
  assets::writeObj(stump_mesh_path_, {split.below}, "skyprune branch stump after the cut: branch frame, metres");
  assets::writeObj(free_mesh_path_, {split.above}, "skyprune free branch piece after the cut: branch frame, metres");

  // The stump stays: static, where the branch was. Bending, in the frame of the wood below the cut
  // (the segment before the cut's, or the root), so that it stands where that wood was.
  Eigen::Isometry3d T_W_stump = T_W_branch;
  if (p_.bending) T_W_stump = k > 0 ? stump_frame_before : branch_frame_W_;
  stump_ = makeBody(stump_storage_, assets::loadMeshFile(stump_mesh_path_).front(), T_W_stump, 0.0,
                    Eigen::Vector3d::Zero(), collision::kStatic, collision::kAll ^ collision::kStatic, true);
  // The free piece: the mass beyond the cut, its CoM from the density model, a rod's inertia.
  const double along_m = std::max(0.0, p_local.z());
  const auto [mass_kg, com_along_m] = partBeyond(along_m);
  const Eigen::Vector3d com_local(0.0, 0.0, com_along_m);
  free_com_local_ = com_local;
  free_radius_m_ = diameterAt_m(along_m) / 2.0;
  const assets::MeshPart free_mesh = assets::loadMeshFile(free_mesh_path_).front();
  free_ = makeBody(free_storage_, transformed(free_mesh, Eigen::Isometry3d(Eigen::Translation3d(-com_local))),
                   T_W_branch * Eigen::Translation3d(com_local), std::max(mass_kg, 1e-3),
                   rodInertia(std::max(mass_kg, 1e-3), p_.branch_length_m - along_m, diameterAt_m(along_m) / 2.0),
                   collision::kBranch, collision::kAll ^ collision::kBlade, false);
  const btVector3 r = toBt(T_W_branch * com_local) - toBt(T_W_com.translation());
  free_->setLinearVelocity(v + w.cross(r));
  free_->setAngularVelocity(w);
  // The piece may come to rest and sleep: still for half a second (World), nothing is computed for
  // it until something touches it again (Bullet wakes it then). "Still" is below 0.05 m/s and
  // 0.3 rad/s, a sixteenth and a third of Bullet's defaults: a thin piece at rest on the ground
  // jitters at up to ~0.15 rad/s about its axis (a millimetre a second at its surface) and ~g dt in
  // speed, and would never sleep below that (tests/physics/test_piece_rest.cpp).
  free_->forceActivationState(ACTIVE_TAG);
  free_->setSleepingThresholds(0.05, 0.3);
}

bool Tree::settlePiece(double max_speed_mps) {
  if (!free_) return false;
  if (piece_settled_) return true;
  btRigidBody& b = *free_;
  const bool asleep = b.getActivationState() == ISLAND_SLEEPING;
  const bool lying = b.getCenterOfMassPosition().z() < free_radius_m_ + 0.02;
  if (!asleep && !(lying && b.getLinearVelocity().length() < max_speed_mps)) return false;
  makeStatic(world_.dynamics(), b);  // wood on the ground: it meets the airframe and other pieces
  piece_settled_ = true;
  return true;
}

std::vector<BranchPiece> Tree::pieces() const {
  auto piece = [](const char* name, const btRigidBody& b, bool attached, const std::string& mesh,
                  const Eigen::Vector3d& com_local) {
    const btTransform& T = b.getCenterOfMassTransform();
    const btQuaternion q = T.getRotation();
    const Eigen::Isometry3d pose = toEigen(T) * Eigen::Translation3d(-com_local);
    return BranchPiece{name, toEigen(T.getOrigin()), Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()), attached, mesh,
                       pose};
  };
  if (!separated_) {
    std::vector<BranchPiece> out;
    if (root_) out.push_back(piece("branch_root", *root_, true, root_mesh_path_, Eigen::Vector3d::Zero()));
    for (const Segment& s : segments_) out.push_back(piece("branch", *s.body, true, s.mesh_path, s.com_local));
    return out;
  }
  return {piece("stump", *stump_, true, stump_mesh_path_, Eigen::Vector3d::Zero()),
          piece("free", *free_, false, free_mesh_path_, free_com_local_)};
}

}  // namespace skyprune::physics
