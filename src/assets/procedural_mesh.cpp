#include "assets/procedural_mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace skyprune::assets {

namespace {

/// Two unit vectors perpendicular to axis and to each other.
std::pair<Eigen::Vector3d, Eigen::Vector3d> basis(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d helper = std::abs(axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d u = axis.cross(helper).normalized();
  return {u, axis.cross(u)};
}

}  // namespace

MeshPart frustumMesh(const std::string& name, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r0_m,
                     double r1_m, int segments) {
  MeshPart m;
  m.name = name;
  const Eigen::Vector3d axis = (p1 - p0).normalized();
  const auto [u, v] = basis(axis);
  const auto n = static_cast<unsigned>(segments);
  for (int end = 0; end < 2; ++end) {
    const Eigen::Vector3d c = end == 0 ? p0 : p1;
    const double r = end == 0 ? r0_m : r1_m;
    for (int k = 0; k < segments; ++k) {
      const double a = 2.0 * M_PI * k / segments;
      m.vertices_m.push_back(c + r * (std::cos(a) * u + std::sin(a) * v));
    }
  }
  m.vertices_m.push_back(p0);  // cap centres
  m.vertices_m.push_back(p1);
  const unsigned c0 = 2 * n, c1 = 2 * n + 1;
  for (unsigned k = 0; k < n; ++k) {
    const unsigned k2 = (k + 1) % n;
    // Side quad as two triangles, wound outwards (u, v, axis is right-handed).
    m.indices.insert(m.indices.end(), {k, k2, n + k2});
    m.indices.insert(m.indices.end(), {k, n + k2, n + k});
    m.indices.insert(m.indices.end(), {c0, k2, k});          // bottom cap faces -axis
    m.indices.insert(m.indices.end(), {c1, n + k, n + k2});  // top cap faces +axis
  }
  return m;
}

void writeObj(const std::string& path, const std::vector<MeshPart>& parts, const std::string& header) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw AssetError(tmp + ": cannot open for writing");
    out << "# " << header << "\n";
    unsigned base = 1;
    char line[128];
    for (const MeshPart& p : parts) {
      out << "o " << p.name << "\n";
      for (const Eigen::Vector3d& v : p.vertices_m) {
        std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", v.x(), v.y(), v.z());
        out << line;
      }
      for (std::size_t i = 0; i + 2 < p.indices.size(); i += 3) {
        out << "f " << base + p.indices[i] << " " << base + p.indices[i + 1] << " " << base + p.indices[i + 2] << "\n";
      }
      base += static_cast<unsigned>(p.vertices_m.size());
    }
    if (!out) throw AssetError(tmp + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

SplitMesh splitByPlane(const MeshPart& mesh, const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  SplitMesh out;
  out.below.name = mesh.name + "_below";
  out.above.name = mesh.name + "_above";
  std::vector<Eigen::Vector3d> cut_points;  // where edges cross the plane, for the caps
  auto side = [&](const Eigen::Vector3d& p) { return (p - point).dot(normal); };
  auto emit = [](MeshPart& m, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const auto i = static_cast<unsigned>(m.vertices_m.size());
    m.vertices_m.insert(m.vertices_m.end(), {a, b, c});
    m.indices.insert(m.indices.end(), {i, i + 1, i + 2});
  };
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const Eigen::Vector3d v[3] = {mesh.vertices_m[mesh.indices[t]], mesh.vertices_m[mesh.indices[t + 1]],
                                  mesh.vertices_m[mesh.indices[t + 2]]};
    const double d[3] = {side(v[0]), side(v[1]), side(v[2])};
    const int n_above = (d[0] > 0) + (d[1] > 0) + (d[2] > 0);
    if (n_above == 3) {
      emit(out.above, v[0], v[1], v[2]);
      continue;
    }
    if (n_above == 0) {
      emit(out.below, v[0], v[1], v[2]);
      continue;
    }
    // One vertex alone on its side: rotate so it is v[i0], keeping the winding.
    const bool lone_above = n_above == 1;
    int i0 = 0;
    for (int i = 0; i < 3; ++i) {
      if ((d[i] > 0) == lone_above) i0 = i;
    }
    const Eigen::Vector3d a = v[i0], b = v[(i0 + 1) % 3], c = v[(i0 + 2) % 3];
    const double da = d[i0], db = d[(i0 + 1) % 3], dc = d[(i0 + 2) % 3];
    const Eigen::Vector3d ab = a + (b - a) * (da / (da - db));
    const Eigen::Vector3d ac = a + (c - a) * (da / (da - dc));
    cut_points.push_back(ab);
    cut_points.push_back(ac);
    MeshPart& lone = lone_above ? out.above : out.below;
    MeshPart& pair = lone_above ? out.below : out.above;
    emit(lone, a, ab, ac);
    emit(pair, ab, b, c);
    emit(pair, ab, c, ac);
  }
  // Caps: a fan around the centroid of the crossing points, ordered by angle in the plane.
  if (cut_points.size() >= 3) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& p : cut_points) centre += p;
    centre /= static_cast<double>(cut_points.size());
    const auto [u, w] = basis(normal.normalized());
    std::sort(cut_points.begin(), cut_points.end(), [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
      return std::atan2((p - centre).dot(w), (p - centre).dot(u)) < std::atan2((q - centre).dot(w), (q - centre).dot(u));
    });
    for (std::size_t k = 0; k < cut_points.size(); ++k) {
      const Eigen::Vector3d& p = cut_points[k];
      const Eigen::Vector3d& q = cut_points[(k + 1) % cut_points.size()];
      if ((p - q).squaredNorm() < 1e-18) continue;
      emit(out.below, centre, p, q);  // counter-clockwise about +normal: faces +normal, out of the lower piece
      emit(out.above, centre, q, p);  // faces -normal, out of the upper piece
    }
  }
  return out;
}

std::pair<double, Eigen::Vector3d> volumeAndCentroid(const MeshPart& mesh) {
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const Eigen::Vector3d& a = mesh.vertices_m[mesh.indices[t]];
    const Eigen::Vector3d& b = mesh.vertices_m[mesh.indices[t + 1]];
    const Eigen::Vector3d& c = mesh.vertices_m[mesh.indices[t + 2]];
    const double v6 = a.dot(b.cross(c));  // 6x the signed tetrahedron volume with the origin
    volume += v6 / 6.0;
    moment += v6 / 24.0 * (a + b + c);
  }
  return {volume, volume != 0.0 ? Eigen::Vector3d(moment / volume) : Eigen::Vector3d::Zero()};
}

}  // namespace skyprune::assets
