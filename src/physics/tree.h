// The tree: a static trunk with a limb, and the branch to cut. The branch bends (the default): a
// chain of rigid segments (physics/beam_chain.h) joined by rotational springs of the stiffness the
// wood's modulus and the tapered section give, with a joint on the planned cut so that the moment
// it carries is the cut section's; the piece between the limb and the first joint is held fixed.
// Rigid (TreeParams::bending false): one dynamic body held to the limb by a fixed constraint. On
// separation the branch's mesh is split at the cut plane: the stump stays on the limb (static),
// the free piece falls under gravity and lands on the ground.
//
// Geometry in W: the branch rises from `base_W_m`, leaning by `lean_rad` about +y (positive tips its
// top towards +x, away from a robot approaching along +x); the limb runs from the base to the trunk
// along +x. Every mesh is written as OBJ and read back through assimp, like the shipped assets.
#pragma once

#include "physics/aerodynamics.h"
#include "physics/beam_chain.h"
#include "physics/collision_shape.h"
#include "physics/world.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <string>
#include <vector>

class btRigidBody;
class btTypedConstraint;
class btDefaultMotionState;

namespace skyprune::physics {

struct TreeParams {
  Eigen::Vector3d base_W_m{1.0, 0.0, 2.0};  ///< where the branch leaves the limb
  double branch_diameter_m = 0.045;         ///< at the base
  double branch_tip_diameter_m = 0.015;
  double branch_length_m = 3.3;
  double branch_mass_kg = 2.9;
  double branch_com_fraction = 0.35;        ///< CoM along the branch from its base (allometry)
  double lean_rad = 0.17;
  /// Heading of the limb about +z: the trunk lies along R_z(yaw) x from the base, and the branch
  /// leans about R_z(yaw) y. 0 (the default): the +x of the description above.
  double yaw_rad = 0.0;
  double trunk_offset_m = 0.8;              ///< trunk axis at base + offset along +x
  double trunk_diameter_m = 0.30;
  double limb_diameter_m = 0.10;
  double friction = 0.6;
  std::string mesh_dir;                     ///< where the generated meshes are written
  std::string branch_mesh_path;             ///< optional: a branch mesh (base at origin, axis +z)
  /// Its number among the trees of one world (physics::setTreePart): the bodies held to different
  /// trees do not collide. -1 (the default): part of no numbered tree, filtered by nothing.
  int tree_index = -1;
  /// Which static wood this Tree builds beside its branch. Own (the default): its trunk and its limb
  /// as one static body. Shared: the trunk as a static body of its own, part of no numbered tree (it
  /// meets the branches of every Tree of the scene as each one's own trunk would), and the limb.
  /// None: the limb alone, another Tree of the scene carrying the trunk. Several branches of one
  /// tree (a pruning job) build one trunk this way instead of one copy per branch.
  enum class Trunk { Own, Shared, None };
  Trunk trunk = Trunk::Own;
  /// The trunk's top (m, W z); unset: 1.5 m above the branch's base. A trunk shared by several
  /// branches reaches 1.5 m above the highest.
  std::optional<double> trunk_top_z_m;
  /// Rigid branch only: at rest it is a static body where it hangs (no fixed joint, nothing to
  /// solve or integrate, no pair with other static bodies) until wake() or a force makes it the
  /// dynamic body on its fixed joint it otherwise is from the start. A job's branches wait so, the
  /// one being cut alone dynamic: the cut's physics is the same, the cost of a branch not touched
  /// is nothing per step. false (the default): dynamic from the start.
  bool static_until_woken = false;
  // Bending (docs/model.md, "Branches that bend").
  bool bending = true;            ///< false: one rigid body, as before bending was modelled
  /// Rigid segments of the chain, >= 1: at most this many, fewer where the chain's highest mode
  /// would be too fast for the physics step (Tree::chain() says how many were built).
  int segments = 8;
  double moe_Pa = 12.0e9;         ///< the wood's modulus of elasticity in bending (species)
  double damping_ratio = 0.05;    ///< of the first bending mode (assumed, docs/model.md)
  /// A joint on this section (distance from the base, m): the planned cut. Unset: the regular grid.
  std::optional<double> joint_at_m;
  /// Still below these speeds (m/s at the CoM, rad/s) for World's half second, a segment may sleep
  /// with the rest of its chain: a branch nothing touches costs nothing to step.
  double sleep_linear_mps = 0.005;
  double sleep_angular_radps = 0.01;
  /// The wind on the bending branch's segments (drag across their axes), from the tree's creation
  /// (the run's start) on; none when has_wind is false.
  WindField wind;
  bool has_wind = false;
};

/// A rigid piece of branch in the scene (for telemetry and rendering).
struct BranchPiece {
  std::string name;  ///< "branch", "stump", "free"
  Eigen::Vector3d p_W_m;
  Eigen::Quaterniond q_W;
  bool attached;
  std::string mesh_path;
  Eigen::Isometry3d mesh_pose_W;  ///< where the mesh file's frame is (the body origin is its CoM)
};

class Tree {
 public:
  Tree(World& world, const TreeParams& p);
  ~Tree();
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;

  /// The body of the planned cut (segmentAt(joint_at_m), or the whole rigid branch) before
  /// separation, nullptr after.
  btRigidBody* branch() { return separated_ ? nullptr : segments_[static_cast<std::size_t>(cut_segment_)].body.get(); }
  bool separated() const { return separated_; }
  bool bends() const { return p_.bending; }
  /// The dynamic segments (1 when rigid), and segment i's body (nullptr after separation).
  int segmentCount() const { return static_cast<int>(segments_.size()); }
  btRigidBody* segment(int i) { return separated_ ? nullptr : segments_[static_cast<std::size_t>(i)].body.get(); }
  const btRigidBody* segment(int i) const {
    return separated_ ? nullptr : segments_[static_cast<std::size_t>(i)].body.get();
  }
  /// The segment holding the section at `along_m` from the base: start <= along < end (the first
  /// below its start, the last beyond its end).
  int segmentAt(double along_m) const;
  /// Bending: the piece between the limb and the first joint (static), null when rigid or after
  /// separation.
  btRigidBody* root() { return separated_ ? nullptr : root_.get(); }
  /// The segment of the planned cut (0 when rigid or no cut is planned).
  int cutSegment() const { return cut_segment_; }
  /// Segment i's material frame in W: the branch frame (base at the origin, +z along the axis) as
  /// that segment carries it; along the branch is z in it. Before separation.
  Eigen::Isometry3d materialFrame_W(int segment) const;
  /// The axis of the planned cut's segment in W: where its line meets the branch's base section
  /// (the branch base itself when rigid and unbent) and the unit direction towards the tip.
  Eigen::Vector3d axisOrigin_W() const { return axisOrigin_W(cut_segment_); }
  Eigen::Vector3d axisDirection_W() const { return axisDirection_W(cut_segment_); }
  /// The same for segment i (before separation; after it, the branch's unbent axis).
  Eigen::Vector3d axisOrigin_W(int segment) const;
  Eigen::Vector3d axisDirection_W(int segment) const;
  /// The bending moment the section at along_m carries (N m, W): the moment the part beyond it
  /// exerts on the part before it, from the joints' springs as the last step left them; between two
  /// joints interpolated linearly (zero at the tip). Bending only.
  Eigen::Vector3d sectionMoment_W(double along_m) const;
  /// The chain as built (joints, segments); empty when rigid.
  const BeamChain& chain() const { return chain_; }
  /// Wakes a chain at rest (something is about to touch it): a frozen chain becomes dynamic. A
  /// rigid branch waiting static (TreeParams::static_until_woken) becomes dynamic on its fixed joint.
  void wake();
  /// A rigid branch that waits static (TreeParams::static_until_woken) and has not been woken.
  bool resting() const { return resting_; }
  /// The chain at rest is frozen: its segments static bodies (in the sag they rest in), its joints
  /// out of the world, so that a robot near it (whose bounding box overlaps it and would keep it
  /// awake in Bullet's island) costs nothing. It starts frozen, thaws on wake(), on a force or
  /// on a dynamic body's contact, and freezes again once Bullet lets it sleep.
  bool frozen() const { return frozen_; }
  /// Diameter of the branch at a distance along its axis from the base (linear taper).
  double diameterAt_m(double along_m) const;
  /// Mass and CoM distance (from the base, along the axis) of the part beyond `along_m`.
  std::pair<double, double> partBeyond(double along_m) const;
  const TreeParams& params() const { return p_; }

  /// Releases the branch from the limb and splits it at the plane (point, normal in W): the stump
  /// below stays fixed, the piece beyond falls with the branch's velocity.
  void separate(const Eigen::Vector3d& point_W_m, const Eigen::Vector3d& normal_W);
  /// Applies a force to segment i of the branch at a point in W (no-op once separated).
  void applyForceAt_W(const Eigen::Vector3d& force_W_N, const Eigen::Vector3d& point_W_m, int segment);
  std::vector<BranchPiece> pieces() const;
  const btRigidBody* freePiece() const { return free_.get(); }
  /// Makes the free piece a static body where it lies, if it lies on the ground (World's, top face
  /// at z = 0: its centre of mass within its section's radius at the cut and 2 cm of it) slower
  /// than max_speed_mps, or sleeps; returns whether it is static (now or already). For a piece
  /// whose cut is over: Bullet lets a piece at rest sleep, but one that rolls on the ground (nothing
  /// in the model resists rolling) never does and would be stepped to the end of the run. A piece
  /// still falling, or leaning on the tree, is left as it is. Once static it still meets dynamic
  /// bodies (the airframe, other pieces) as a static body does.
  bool settlePiece(double max_speed_mps);
  bool pieceSettled() const { return piece_settled_; }
  /// The stump left on the limb after the cut (static), null before it.
  btRigidBody* stump() { return stump_.get(); }
  /// The static trunk-and-limb mesh (world frame).
  const std::string& staticMeshPath() const { return tree_mesh_path_; }

 private:
  struct Body {
    CollisionShape shape;
    std::unique_ptr<btDefaultMotionState> motion;
    std::unique_ptr<btRigidBody> body;
  };
  std::unique_ptr<btRigidBody> makeBody(Body& storage, const assets::MeshPart& mesh_local,
                                        const Eigen::Isometry3d& pose_W, double mass_kg,
                                        const Eigen::Vector3d& inertia, int group, int mask, bool held);
  /// The same with the tree part given (setTreePart; -1: none) instead of TreeParams::tree_index.
  std::unique_ptr<btRigidBody> makeBody(Body& storage, const assets::MeshPart& mesh_local,
                                        const Eigen::Isometry3d& pose_W, double mass_kg,
                                        const Eigen::Vector3d& inertia, int group, int mask, bool held,
                                        int tree_part);

  struct Segment {
    Body storage;
    std::unique_ptr<btRigidBody> body;
    Eigen::Vector3d com_local = Eigen::Vector3d::Zero();  ///< its CoM in the branch frame
    std::string mesh_path;                                ///< its part of the mesh, branch frame
  };
  void buildRigid();
  /// The rigid branch's fixed joint to the limb, and the branch dynamic on it.
  void holdRigid();
  void buildChain();
  /// The joints' springs and the wind's drag for the coming step (World::addBeforeStep).
  void applyBending();
  /// Joint j's spring moment on the body before it (N m, W), from the relative rotation.
  Eigen::Vector3d jointMoment_W(std::size_t j) const;
  void removeBranchBodies();
  void freeze();
  void thaw();
  /// A dynamic body penetrates a frozen segment (checked before each step).
  bool touchedWhileFrozen() const;

  World& world_;
  TreeParams p_;
  assets::MeshPart branch_mesh_local_;  ///< branch frame: base at the origin, axis +z
  Eigen::Isometry3d branch_frame_W_;
  Body static_tree_, trunk_storage_;
  std::unique_ptr<btRigidBody> trunk_body_;  ///< Trunk::Shared: the trunk (static_body_ the limb)
  Body root_storage_, stump_storage_, free_storage_;
  std::unique_ptr<btRigidBody> static_body_;
  std::unique_ptr<btRigidBody> root_;  ///< bending: the piece between the limb and the first joint
  std::vector<Segment> segments_;     ///< in creation order, base to tip
  std::vector<std::unique_ptr<btTypedConstraint>> joints_;  ///< joint j holds segment j
  BeamChain chain_;
  int cut_segment_ = 0;
  int before_step_id_ = -1;
  long steps_ = 0;  ///< World steps since the tree was built (the wind's clock)
  bool frozen_ = false;
  bool resting_ = false;  ///< rigid, waiting static (TreeParams::static_until_woken)
  std::unique_ptr<btRigidBody> stump_, free_;
  bool separated_ = false;
  bool piece_settled_ = false;
  std::string stump_mesh_path_, free_mesh_path_, branch_mesh_path_, tree_mesh_path_, root_mesh_path_;
  Eigen::Vector3d free_com_local_ = Eigen::Vector3d::Zero();
  double free_radius_m_ = 0.0;  ///< the free piece's section at the cut
};

}  // namespace skyprune::physics
