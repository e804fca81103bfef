// One body of a scene at one instant, as the poses file records it (sim/poses.h): what a mission
// lists of its scene (Mission::addPoses) besides the airframe.
#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace skyprune::sim {

/// One body of the scene at one instant.
struct PoseBody {
  std::string name;                 ///< unique at any instant: "airframe", "blade0", "tree0/segment3", ...
  const char* kind;                 ///< airframe | blade | tree | branch_root | branch_segment | stump | piece
  int tree = -1;                    ///< the tree it belongs to (tree.branches index in a job, 0 in a cut), -1 none
  std::vector<std::string> meshes;  ///< mesh files drawn at the pose (every part of each)
  Eigen::Isometry3d pose_W = Eigen::Isometry3d::Identity();  ///< the meshes' frame -> W
};

}  // namespace skyprune::sim
