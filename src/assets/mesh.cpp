#include "assets/mesh.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <sys/stat.h>

#include <deque>
#include <filesystem>
#include <mutex>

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

/// What identifies one version of a file on disk.
struct FileStamp {
  dev_t dev = 0;
  ino_t ino = 0;
  off_t size = 0;
  timespec mtime{};
  bool operator==(const FileStamp& o) const {
    return dev == o.dev && ino == o.ino && size == o.size && mtime.tv_sec == o.mtime.tv_sec &&
           mtime.tv_nsec == o.mtime.tv_nsec;
  }
};

bool stampOf(const std::string& path, FileStamp& out) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  out = {st.st_dev, st.st_ino, st.st_size, st.st_mtim};
  return true;
}

/// The meshes read (or written) so far in this process, oldest first; a few dozen at most (the
/// shipped assets and the last runs' generated meshes), so a linear search is the fastest.
struct MeshCache {
  struct Entry {
    std::string path;
    FileStamp stamp;
    std::vector<MeshPart> parts;
  };
  static constexpr std::size_t kMaxEntries = 32;
  std::mutex mutex;
  std::deque<Entry> entries;

  void put(const std::string& path, const FileStamp& stamp, std::vector<MeshPart> parts) {
    const std::lock_guard<std::mutex> lock(mutex);
    for (auto it = entries.begin(); it != entries.end(); ++it) {
      if (it->path == path) {
        entries.erase(it);
        break;
      }
    }
    entries.push_back({path, stamp, std::move(parts)});
    if (entries.size() > kMaxEntries) entries.pop_front();
  }
  bool get(const std::string& path, const FileStamp& stamp, std::vector<MeshPart>& out) {
    const std::lock_guard<std::mutex> lock(mutex);
    for (const Entry& e : entries) {
      if (e.path == path && e.stamp == stamp) {
        out = e.parts;
        return true;
      }
    }
    return false;
  }
};

MeshCache& cache() {
  static MeshCache c;
  return c;
}

}  // namespace

std::vector<MeshPart> loadMeshFile(const std::string& path) {
  FileStamp stamp;
  if (!stampOf(path, stamp)) return importMeshFile(path);  // missing or not a file: its error
  std::vector<MeshPart> parts;
  if (cache().get(path, stamp, parts)) return parts;
  parts = importMeshFile(path);
  FileStamp after;
  if (stampOf(path, after) && after == stamp) cache().put(path, stamp, parts);  // unchanged while read
  return parts;
}

void rememberMeshFile(const std::string& path, std::vector<MeshPart> parts) {
  FileStamp stamp;
  if (stampOf(path, stamp)) cache().put(path, stamp, std::move(parts));
}

void clearMeshCache() {
  const std::lock_guard<std::mutex> lock(cache().mutex);
  cache().entries.clear();
}

std::vector<MeshPart> importMeshFile(const std::string& path) {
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
