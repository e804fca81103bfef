// replay.glb: the run as an animated glTF 2.0 binary (tinygltf writes it). glTF is y-up; the scene's
// root node turns skyprune's z-up W into it (a -90 degree rotation about x), so that Blender and
// glTF viewers show the ground level.
#include "replay/replay.h"

#include <tiny_gltf.h>

#include <cstring>
#include <stdexcept>

namespace skyprune::replay {

namespace {

/// Appends raw bytes to buffer 0 as a new buffer view (4-byte aligned); returns its index.
int addView(tinygltf::Model& m, const void* data, std::size_t bytes, int target = 0) {
  std::vector<unsigned char>& buf = m.buffers[0].data;
  while (buf.size() % 4 != 0) buf.push_back(0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = buf.size();
  v.byteLength = bytes;
  if (target != 0) v.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  m.bufferViews.push_back(v);
  return static_cast<int>(m.bufferViews.size()) - 1;
}

int addAccessor(tinygltf::Model& m, int view, int component, int type, std::size_t count,
                std::vector<double> min = {}, std::vector<double> max = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size()) - 1;
}

int addFloats(tinygltf::Model& m, const std::vector<float>& v, int type, int components, bool bounds = false) {
  const int view = addView(m, v.data(), v.size() * sizeof(float));
  std::vector<double> lo, hi;
  if (bounds && !v.empty()) {
    lo.assign(components, 1e300);
    hi.assign(components, -1e300);
    for (std::size_t i = 0; i < v.size(); ++i) {
      lo[i % components] = std::min(lo[i % components], static_cast<double>(v[i]));
      hi[i % components] = std::max(hi[i % components], static_cast<double>(v[i]));
    }
  }
  return addAccessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, type, v.size() / components, lo, hi);
}

/// A colour for a body part, as the video draws it.
std::array<double, 4> partColour(const std::string& kind, const std::string& part) {
  if (kind == "tree" || kind == "branch_root") return {0.40, 0.28, 0.18, 1};
  if (kind == "branch_segment" || kind == "stump" || kind == "piece") return {0.45, 0.33, 0.20, 1};
  if (part == "teeth") return {0.30, 0.30, 0.32, 1};
  if (part == "stripe") return {0.90, 0.55, 0.05, 1};
  if (part == "nut") return {0.20, 0.20, 0.22, 1};
  if (kind == "blade") return {0.85, 0.85, 0.90, 1};
  if (part.rfind("rotor", 0) == 0 || part == "propeller") return {0.12, 0.12, 0.13, 1};
  if (part == "blur_disc") return {0.15, 0.15, 0.17, 0.22};
  if (part.rfind("duct", 0) == 0) return {0.20, 0.35, 0.65, 1};
  if (part == "cutter_arm" || part == "saw_motor") return {0.85, 0.45, 0.10, 1};
  return {0.78, 0.76, 0.72, 1};
}

/// One glTF mesh of every part of the files (a primitive per part); -1 when none could be read.
int addMesh(tinygltf::Model& m, const RunFolder& run, const std::vector<std::string>& files, const std::string& kind,
            const std::string& name, bool propeller_only = false) {
  tinygltf::Mesh mesh;
  mesh.name = name;
  for (const std::string& file : files) {
    const auto it = run.meshes.find(file);
    if (it == run.meshes.end() || !it->second.found) continue;
    for (const assets::MeshPart& part : it->second.parts) {
      if (propeller_only && part.name != "propeller") continue;
      if (!propeller_only && kind == "airframe" && part.name.rfind("rotor", 0) == 0 &&
          std::any_of(run.poses.rotors.begin(), run.poses.rotors.end(), [](const RotorTrack& r) { return !r.mesh.empty(); })) {
        continue;  // the propellers are nodes of their own
      }
      if (part.vertices_m.empty() || part.indices.empty()) continue;
      std::vector<float> xyz;
      for (const Eigen::Vector3d& v : part.vertices_m) {
        for (int k = 0; k < 3; ++k) xyz.push_back(static_cast<float>(v[k]));
      }
      tinygltf::Primitive prim;
      prim.attributes["POSITION"] = addFloats(m, xyz, TINYGLTF_TYPE_VEC3, 3, true);
      const int iv = addView(m, part.indices.data(), part.indices.size() * sizeof(unsigned),
                             TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      prim.indices = addAccessor(m, iv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, part.indices.size());
      prim.mode = TINYGLTF_MODE_TRIANGLES;
      tinygltf::Material mat;
      mat.name = kind + ":" + part.name;
      const std::array<double, 4> c = partColour(kind, part.name);
      mat.pbrMetallicRoughness.baseColorFactor = {c[0], c[1], c[2], c[3]};
      mat.pbrMetallicRoughness.metallicFactor = kind == "blade" ? 0.6 : 0.0;
      mat.pbrMetallicRoughness.roughnessFactor = 0.7;
      mat.doubleSided = true;
      if (c[3] < 1.0) mat.alphaMode = "BLEND";
      m.materials.push_back(mat);
      prim.material = static_cast<int>(m.materials.size()) - 1;
      mesh.primitives.push_back(prim);
    }
  }
  if (mesh.primitives.empty()) return -1;
  m.meshes.push_back(mesh);
  return static_cast<int>(m.meshes.size()) - 1;
}

void addChannel(tinygltf::Animation& anim, int input, int output, int node, const char* path, const char* interp) {
  tinygltf::AnimationSampler s;
  s.input = input;
  s.output = output;
  s.interpolation = interp;
  anim.samplers.push_back(s);
  tinygltf::AnimationChannel c;
  c.sampler = static_cast<int>(anim.samplers.size()) - 1;
  c.target_node = node;
  c.target_path = path;
  anim.channels.push_back(c);
}

}  // namespace

void writeReplayGlb(const RunFolder& run, const std::filesystem::path& out) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "skyprune view";
  m.buffers.resize(1);
  const Poses& poses = run.poses;

  // Every frame's time, one accessor shared by the whole-run samplers.
  std::vector<float> times(static_cast<std::size_t>(poses.frames));
  for (long k = 0; k < poses.frames; ++k) times[static_cast<std::size_t>(k)] = static_cast<float>(static_cast<double>(k) * poses.frame_dt_s);
  const int all_times = addFloats(m, times, TINYGLTF_TYPE_SCALAR, 1, true);

  tinygltf::Node root;
  root.name = "skyprune_W (z up)";
  root.rotation = {-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)};  // W's z up -> glTF's y up
  m.nodes.push_back(root);
  tinygltf::Animation anim;
  anim.name = "run";
  int airframe_node = -1;
  for (const BodyTrack& b : poses.bodies) {
    tinygltf::Node node;
    node.name = b.name;
    node.mesh = addMesh(m, run, b.meshes, b.kind, b.name);
    m.nodes.push_back(node);
    const int index = static_cast<int>(m.nodes.size()) - 1;
    m.nodes[0].children.push_back(index);
    if (b.kind == "airframe" && airframe_node < 0) airframe_node = index;
    std::vector<float> t, r;
    for (long i = 0; i < b.frames; ++i) {
      for (int k = 0; k < 3; ++k) t.push_back(b.samples[static_cast<std::size_t>(7 * i + k)]);
      for (int k = 3; k < 7; ++k) r.push_back(b.samples[static_cast<std::size_t>(7 * i + k)]);
    }
    const bool whole = b.first_frame == 0 && b.frames == poses.frames;
    int input = all_times;
    if (!whole) {
      const std::vector<float> own(times.begin() + b.first_frame, times.begin() + b.first_frame + b.frames);
      input = addFloats(m, own, TINYGLTF_TYPE_SCALAR, 1, true);
      // Shown only within its track: scale 1 there, 0 before and after (step interpolation).
      std::vector<float> st, sv;
      const auto key = [&](float time, float s) {
        st.push_back(time);
        for (int k = 0; k < 3; ++k) sv.push_back(s);
      };
      if (b.first_frame > 0) key(0.0f, 0.0f);
      key(times[static_cast<std::size_t>(b.first_frame)], 1.0f);
      if (b.first_frame + b.frames < poses.frames) key(times[static_cast<std::size_t>(b.first_frame + b.frames)], 0.0f);
      addChannel(anim, addFloats(m, st, TINYGLTF_TYPE_SCALAR, 1, true), addFloats(m, sv, TINYGLTF_TYPE_VEC3, 3), index,
                 "scale", "STEP");
    }
    if (b.frames == 0) continue;
    addChannel(anim, input, addFloats(m, t, TINYGLTF_TYPE_VEC3, 3), index, "translation", "LINEAR");
    addChannel(anim, input, addFloats(m, r, TINYGLTF_TYPE_VEC4, 4), index, "rotation", "LINEAR");
  }
  // The propellers, children of the airframe, turning about +z_B at their hubs.
  for (const RotorTrack& r : poses.rotors) {
    if (r.mesh.empty() || airframe_node < 0) continue;
    tinygltf::Node node;
    node.name = r.name + "_propeller";
    node.translation = {r.hub_B_m.x(), r.hub_B_m.y(), r.hub_B_m.z()};
    node.mesh = addMesh(m, run, {r.mesh}, "airframe", node.name, true);
    m.nodes.push_back(node);
    const int index = static_cast<int>(m.nodes.size()) - 1;
    m.nodes[static_cast<std::size_t>(airframe_node)].children.push_back(index);
    std::vector<float> q;
    for (float a : r.angle_rad) {
      for (float v : {0.0f, 0.0f, std::sin(0.5f * a), std::cos(0.5f * a)}) q.push_back(v);
    }
    addChannel(anim, all_times, addFloats(m, q, TINYGLTF_TYPE_VEC4, 4), index, "rotation", "LINEAR");
  }
  m.animations.push_back(anim);
  tinygltf::Scene scene;
  scene.name = "run";
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  const std::filesystem::path tmp = out.string() + ".tmp";
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&m, tmp.string(), false, true, false, true)) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(tmp.string() + ": cannot write the glTF file");
  }
  std::filesystem::rename(tmp, out);
}

}  // namespace skyprune::replay
