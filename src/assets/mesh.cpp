#include "assets/mesh.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>

namespace skyprune::assets {

namespace {

void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, std::vector<MeshPart>& out) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    MeshPart part;
    part.name = mesh->mName.length > 0 ? mesh->mName.C_Str() : node->mName.C_Str();
    part.vertices_m.reserve(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = T * mesh->mVertices[v];
      part.vertices_m.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no volume
      part.indices.insert(part.indices.end(), face.mIndices, face.mIndices + 3);
    }
    if (!part.indices.empty()) out.push_back(std::move(part));
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], T, out);
}

}  // namespace

std::vector<MeshPart> loadMeshFile(const std::string& path) {
  if (!std::filesystem::exists(path)) throw AssetError(path + ": mesh file not found");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    throw AssetError(path + ": cannot read mesh: " + importer.GetErrorString());
  }
  std::vector<MeshPart> parts;
  collect(scene, scene->mRootNode, aiMatrix4x4(), parts);
  if (parts.empty()) throw AssetError(path + ": the file holds no triangle mesh");
  return parts;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> partBounds(const MeshPart& part) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1e300);
  for (const Eigen::Vector3d& v : part.vertices_m) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo, hi};
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> meshBounds(const std::vector<MeshPart>& parts) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1e300);
  for (const MeshPart& p : parts) {
    const auto [plo, phi] = partBounds(p);
    lo = lo.cwiseMin(plo);
    hi = hi.cwiseMax(phi);
  }
  return {lo, hi};
}

}  // namespace skyprune::assets
