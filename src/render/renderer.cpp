#include "render/renderer.h"

#include "assets/mesh.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <optional>
#include <tuple>
#include <cmath>
#include <numbers>
#include <string>

namespace skyprune::render {

namespace {

void checkGl(const char* what) {
  std::string errors;
  for (GLenum e = glGetError(); e != GL_NO_ERROR; e = glGetError()) {
    errors += (errors.empty() ? "" : ", ") + std::to_string(e);
  }
  if (!errors.empty()) throw RenderError(std::string("OpenGL error(s) ") + errors + " in " + what);
}

// Shared vertex stage of the lit pass: world position, normal and the sun's clip position.
constexpr const char* kSceneVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat3 u_normal_mat;
uniform mat4 u_view_proj;
uniform mat4 u_light_view_proj;
out vec3 v_pos_W;
out vec3 v_normal_W;
out vec4 v_pos_L;
invariant gl_Position;  // the depth program computes the same position the same way (translucent pass)
void main() {
  vec4 p = u_model * vec4(a_pos, 1.0);
  v_pos_W = p.xyz;
  v_normal_W = u_normal_mat * a_normal;
  v_pos_L = u_light_view_proj * p;
  gl_Position = u_view_proj * p;
}
)";

// Blinn-Phong with a hemisphere ambient term, soft shadows, distance haze toward the horizon colour;
// output in display (gamma 2.2) space.
constexpr const char* kSceneFsHead = R"(#version 330 core
in vec3 v_pos_W;
in vec3 v_normal_W;
uniform vec3 u_rgb;
uniform float u_alpha;
uniform vec3 u_sun_W;
uniform vec3 u_eye_W;
uniform vec3 u_horizon;
out vec4 o_color;
)";

// One bilinear comparison tap: the sampler (GL_LINEAR with a compare mode) already filters the 2x2
// depth tests around the point, and at 2048 texels over 12 m a texel is about a pixel of the chase
// view, so edges come out soft. More taps cost more than anything else on a CPU GL.
constexpr const char* kShadowFn = R"(
uniform int u_shadows;
uniform sampler2DShadow u_shadow_map;
in vec4 v_pos_L;
float sunVisibility() {
  if (u_shadows == 0) return 1.0;
  vec3 c = v_pos_L.xyz / v_pos_L.w * 0.5 + 0.5;
  if (any(lessThan(c, vec3(0.0))) || any(greaterThan(c, vec3(1.0)))) return 1.0;
  return texture(u_shadow_map, vec3(c.xy, c.z - 0.0015));
}
)";

// Display gamma: x^(1/2.2) as a sum of the square, fourth and eighth roots (a minimax fit, within
// 0.44 of an 8-bit level over [0, 1], exact at 0). On a CPU GL a root is one instruction and pow a
// log and an exponential per channel: the three pow calls were a fifth of the lit meshes' cost.
constexpr const char* kSceneFsMain = R"(
vec3 displayGamma(vec3 x) {
  vec3 r2 = sqrt(x), r4 = sqrt(r2), r8 = sqrt(r4);
  return clamp(0.8165557 * r2 + 0.2470060 * r4 - 0.0618459 * r8, 0.0, 1.0);
}
void main() {
  vec3 n = normalize(v_normal_W);
  if (!gl_FrontFacing) n = -n;  // windings of asset files vary; light the side we see
  vec3 base = u_rgb;
  float shininess = 48.0, spec_gain = 0.35;
  float dist = length(u_eye_W - v_pos_W);
  vec3 v = normalize(u_eye_W - v_pos_W);
  vec3 h = normalize(v + u_sun_W);
  float ndl = max(dot(n, u_sun_W), 0.0);
  float spec = ndl > 0.0 ? pow(max(dot(n, h), 0.0), shininess) * spec_gain : 0.0;
  float vis = ndl > 0.0 ? sunVisibility() : 0.0;  // faces turned from the sun need no lookup
  vec3 ambient = base * mix(vec3(0.22, 0.20, 0.18), vec3(0.32, 0.36, 0.42), 0.5 + 0.5 * n.z);
  vec3 lin = ambient + vis * (base * 0.85 * ndl + vec3(spec));
  vec3 col = displayGamma(clamp(lin, 0.0, 1.0));
  col = mix(col, u_horizon, smoothstep(40.0, 160.0, dist));
  o_color = vec4(col, u_alpha);
}
)";

// The patch of ground where shadows can fall: a flat plane under a fixed sun has the same lighting
// everywhere, so the host passes its lit and shadowed colours (already in display space) for the
// grass and the grid lines, and the fragment blends them by the grid's coverage, the sun's
// visibility and the haze; no normalisation, no pow.
constexpr const char* kGroundVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_view_proj;
uniform mat4 u_light_view_proj;
out vec3 v_pos_W;
out vec4 v_pos_L;
void main() {
  v_pos_W = a_pos;
  v_pos_L = u_light_view_proj * vec4(a_pos, 1.0);
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
)";

constexpr const char* kGroundFsHead = R"(#version 330 core
in vec3 v_pos_W;
uniform vec3 u_eye_W;
out vec4 o_color;
)";

constexpr const char* kGroundFsMain = R"(
void main() { o_color = vec4(groundColour(v_pos_W.xy, length(u_eye_W - v_pos_W), sunVisibility()), 1.0); }
)";

constexpr const char* kDepthVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_model;
uniform mat4 u_light_view_proj;
invariant gl_Position;
void main() {
  vec4 p = u_model * vec4(a_pos, 1.0);
  gl_Position = u_light_view_proj * p;
}
)";

constexpr const char* kDepthFs = R"(#version 330 core
void main() {}
)";

// The backdrop: a full-screen triangle at the far plane, drawn after every mesh wherever nothing
// covers the pixel (depth still at the clear). The view ray is affine in NDC at a fixed depth, so
// the vertex stage computes it and the interpolated ray is exact; and so is its height, which as a
// clip distance cuts the triangle along the horizon: drawn twice, once for the sky (u_side = +1)
// and once for the ground (u_side = -1), each pixel runs only the shader of its side. The ground is
// found where the pixel's ray meets z = 0, so it costs no geometry and no depth. It is in full sun
// here; where shadows can fall, a rasterised patch of ground with the shadow lookup was drawn first
// and marked in the stencil.
constexpr const char* kBackdropVs = R"(#version 330 core
uniform mat4 u_inv_view_proj;
uniform vec3 u_eye_W;
uniform float u_side;
out vec3 v_ray_W;
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  vec4 far_W = u_inv_view_proj * vec4(p, 1.0, 1.0);
  v_ray_W = far_W.xyz / far_W.w - u_eye_W;
  gl_ClipDistance[0] = u_side * v_ray_W.z;
  gl_Position = vec4(p, 1.0, 1.0);
}
)";

constexpr const char* kSkyFs = R"(#version 330 core
in vec3 v_ray_W;
uniform vec3 u_horizon;
out vec4 o_color;
void main() {
  float up = max(v_ray_W.z, 0.0) * inversesqrt(dot(v_ray_W, v_ray_W));  // sine of the elevation
  o_color = vec4(mix(u_horizon, vec3(0.33, 0.52, 0.80), sqrt(up)), 1.0);
}
)";

// Shared by the backdrop and the shadowed patch: the grid's analytic coverage (1 m lines fading out
// by 40 m, 5 m lines) and the haze toward the horizon colour, from the ground point and its distance.
constexpr const char* kGridFn = R"(
uniform vec3 u_horizon;
uniform vec3 u_grass_lit, u_grass_shade, u_line_lit, u_line_shade;
float gridLine(vec2 g, float dist) {
  vec2 per_m = 1.0 / max(fwidth(g), vec2(1e-6));                 // pixels per metre along x and y
  vec2 d1 = abs(fract(g - 0.5) - 0.5) * per_m;                    // pixels to the nearest 1 m line
  vec2 d5 = abs(fract(0.2 * g - 0.5) - 0.5) * (5.0 * per_m);      // pixels to the nearest 5 m line
  float minor = (1.0 - clamp(min(d1.x, d1.y), 0.0, 1.0)) * (1.0 - smoothstep(15.0, 40.0, dist));
  float major = 1.0 - clamp(min(d5.x, d5.y) / 1.5, 0.0, 1.0);
  return max(0.55 * minor, 0.8 * major);
}
vec3 groundColour(vec2 g, float dist, float sun_visibility) {
  vec3 col = mix(mix(u_grass_shade, u_grass_lit, sun_visibility), mix(u_line_shade, u_line_lit, sun_visibility),
                 gridLine(g, dist));
  return mix(col, u_horizon, smoothstep(40.0, 160.0, dist));
}
)";

constexpr const char* kBackdropGroundFsMain = R"(
in vec3 v_ray_W;
uniform vec3 u_eye_W;
out vec4 o_color;
void main() {
  // Where the ray meets z = 0, in units of the ray; rays at the horizon get a far point, where
  // the haze is complete long before.
  float t = min(max(u_eye_W.z, 1e-3) / max(-v_ray_W.z, 1e-9), 1e4);
  o_color = vec4(groundColour(u_eye_W.xy + t * v_ray_W.xy, t * length(v_ray_W), 1.0), 1.0);
}
)";

// Composite of the multisampled object layer: the mean of a pixel's samples is its colour
// premultiplied by coverage (the layer is cleared to transparent black), so blending ONE,
// ONE_MINUS_SRC_ALPHA lays it over the background with antialiased edges.
constexpr const char* kCompositeVs = R"(#version 330 core
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

constexpr const char* kCompositeFs = R"(#version 330 core
uniform sampler2DMS u_layer;
uniform int u_samples;
out vec4 o_color;
void main() {  // resolves the samples here: one pass instead of a resolve blit and a copy
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 sum = vec4(0.0);
  for (int i = 0; i < u_samples; ++i) sum += texelFetch(u_layer, p, i);
  o_color = sum / float(u_samples);
}
)";

const Eigen::Vector3f kHorizon(0.80f, 0.86f, 0.92f);
const Eigen::Vector3f kGroundRgb(0.36f, 0.46f, 0.30f);
constexpr double kShadowHalf_m = 6.0;  // the sun's map covers +-6 m around the robot

GLuint compile(GLenum type, const char* src, const char* name) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::array<char, 4096> log{};
    glGetShaderInfoLog(s, static_cast<GLsizei>(log.size()), nullptr, log.data());
    glDeleteShader(s);
    throw RenderError(std::string("cannot compile shader ") + name + ": " + log.data());
  }
  return s;
}

GLuint link(const char* vs, const char* fs, const char* name) {
  const GLuint v = compile(GL_VERTEX_SHADER, vs, name);
  const GLuint f = compile(GL_FRAGMENT_SHADER, fs, name);
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::array<char, 4096> log{};
    glGetProgramInfoLog(p, static_cast<GLsizei>(log.size()), nullptr, log.data());
    glDeleteProgram(p);
    throw RenderError(std::string("cannot link shader program ") + name + ": " + log.data());
  }
  checkGl(name);
  return p;
}

GLint loc(GLuint prog, const char* name) { return glGetUniformLocation(prog, name); }

void setMat4(GLuint prog, const char* name, const Eigen::Matrix4d& m) {
  const Eigen::Matrix4f f = m.cast<float>();
  glUniformMatrix4fv(loc(prog, name), 1, GL_FALSE, f.data());  // Eigen is column-major, as GL wants
}

void setVec3(GLuint prog, const char* name, const Eigen::Vector3f& v) {
  glUniform3f(loc(prog, name), v.x(), v.y(), v.z());
}

void requireComplete(const char* what) {
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    throw RenderError(std::string("framebuffer ") + what + " incomplete (status " + std::to_string(status) + ")");
  }
}

// Interleaved position + normal for glDrawArrays, normals flat per triangle.
std::vector<float> flatTriangles(const assets::MeshPart& part) {
  std::vector<float> out;
  out.reserve(part.indices.size() * 6);
  for (size_t t = 0; t + 2 < part.indices.size(); t += 3) {
    const Eigen::Vector3d& a = part.vertices_m[part.indices[t]];
    const Eigen::Vector3d& b = part.vertices_m[part.indices[t + 1]];
    const Eigen::Vector3d& c = part.vertices_m[part.indices[t + 2]];
    Eigen::Vector3d n = (b - a).cross(c - a);
    n = n.norm() > 0 ? n.normalized() : Eigen::Vector3d::UnitZ();
    for (const Eigen::Vector3d* p : {&a, &b, &c}) {
      for (int i = 0; i < 3; ++i) out.push_back(static_cast<float>((*p)[i]));
      for (int i = 0; i < 3; ++i) out.push_back(static_cast<float>(n[i]));
    }
  }
  return out;
}

// Corner k (0..7) of the box [lo, hi]: bit 0 picks x, bit 1 y, bit 2 z.
Eigen::Vector3d boxCorner(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int k) {
  return {(k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z()};
}

// Boxes around pieces of a part, for the screen rectangles of the multisampled layer. A long part
// (a branch) seen at a slant has a screen box far larger than itself; cut along its long axis into
// up to 8 pieces (triangles binned by centroid), its boxes hug it.
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boundingChunks(const assets::MeshPart& part,
                                                                        const Eigen::Vector3d& lo,
                                                                        const Eigen::Vector3d& hi) {
  const Eigen::Vector3d extent = hi - lo;
  Eigen::Index axis = 0;
  extent.maxCoeff(&axis);
  std::array<double, 3> sorted{extent.x(), extent.y(), extent.z()};
  std::sort(sorted.begin(), sorted.end());
  const int pieces = sorted[1] > 0 ? std::clamp(static_cast<int>(sorted[2] / (2.0 * sorted[1])), 1, 8) : 1;
  if (pieces == 1 || part.indices.size() < 3) return {{lo, hi}};
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes(
      static_cast<std::size_t>(pieces), {Eigen::Vector3d::Constant(1e300), Eigen::Vector3d::Constant(-1e300)});
  for (std::size_t t = 0; t + 2 < part.indices.size(); t += 3) {
    const Eigen::Vector3d& a = part.vertices_m[part.indices[t]];
    const Eigen::Vector3d& b = part.vertices_m[part.indices[t + 1]];
    const Eigen::Vector3d& c = part.vertices_m[part.indices[t + 2]];
    const double u = ((a + b + c)[axis] / 3.0 - lo[axis]) / extent[axis];
    auto& box = boxes[static_cast<std::size_t>(std::clamp(static_cast<int>(u * pieces), 0, pieces - 1))];
    for (const Eigen::Vector3d* v : {&a, &b, &c}) {
      box.first = box.first.cwiseMin(*v);
      box.second = box.second.cwiseMax(*v);
    }
  }
  boxes.erase(std::remove_if(boxes.begin(), boxes.end(), [](const auto& bx) { return bx.first.x() > bx.second.x(); }),
              boxes.end());
  return boxes;
}

/// The unit cube [-0.5, 0.5]^3 (kUnitBoxMesh), outward counter-clockwise faces.
assets::MeshPart unitBox() {
  assets::MeshPart box;
  box.name = "box";
  for (int i = 0; i < 8; ++i) box.vertices_m.emplace_back((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
  // Each face as two triangles, counter-clockwise seen from outside.
  box.indices = {0, 2, 3, 0, 3, 1,   // -z
                 4, 5, 7, 4, 7, 6,   // +z
                 0, 1, 5, 0, 5, 4,   // -y
                 2, 6, 7, 2, 7, 3,   // +y
                 0, 4, 6, 0, 6, 2,   // -x
                 1, 3, 7, 1, 7, 5};  // +x
  return box;
}

/// The kerf's slab (kerfMeshPath): the circular segment x <= 2 fraction - 1 of the unit disc,
/// z in [-0.5, 0.5]; its arc in steps of at most 1/64 turn.
assets::MeshPart kerfSegment(double fraction) {
  assets::MeshPart slab;
  slab.name = "kerf";
  const double phi0 = std::acos(std::clamp(2.0 * fraction - 1.0, -1.0, 1.0));  // arc from phi0 to 2 pi - phi0
  const double arc = 2.0 * (std::numbers::pi - phi0);
  const int n = std::max(2, static_cast<int>(std::ceil(64.0 * arc / (2.0 * std::numbers::pi))));
  // Vertex 2 i is the arc's point i at z = -0.5, 2 i + 1 the same at z = +0.5.
  for (int i = 0; i <= n; ++i) {
    const double phi = phi0 + arc * i / n;
    for (const double z : {-0.5, 0.5}) slab.vertices_m.emplace_back(std::cos(phi), std::sin(phi), z);
  }
  const auto u = [](int i) { return static_cast<unsigned>(i); };
  for (int i = 1; i < n; ++i) {  // the two faces: fans from the arc's first point (the segment is convex)
    slab.indices.insert(slab.indices.end(), {u(0), u(2 * i), u(2 * i + 2)});
    slab.indices.insert(slab.indices.end(), {u(1), u(2 * i + 3), u(2 * i + 1)});
  }
  for (int i = 0; i <= n; ++i) {  // the rim along the arc, and the cut's floor (the chord) from point n to 0
    const int a = i, b = i < n ? i + 1 : 0;
    slab.indices.insert(slab.indices.end(), {u(2 * a), u(2 * a + 1), u(2 * b + 1), u(2 * a), u(2 * b + 1), u(2 * b)});
  }
  return slab;
}

void uploadInterleaved(const std::vector<float>& data, GLuint& vao, GLuint& vbo) {
  glGenVertexArrays(1, &vao);
  glGenBuffers(1, &vbo);
  glBindVertexArray(vao);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
  const auto stride = static_cast<GLsizei>(6 * sizeof(float));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(3 * sizeof(float)));
  glBindVertexArray(0);
}

// Makes prog current and sets the ground's colours (grass and grid lines, lit and shadowed) with the
// eye and the horizon. The ground's lighting is uniform (normal +z, fixed sun), computed here.
void setGroundUniforms(GLuint prog, const Eigen::Vector3f& eye) {
  const auto display = [](const Eigen::Vector3f& linear) {
    return Eigen::Vector3f(std::pow(std::clamp(linear.x(), 0.0f, 1.0f), 1.0f / 2.2f),
                           std::pow(std::clamp(linear.y(), 0.0f, 1.0f), 1.0f / 2.2f),
                           std::pow(std::clamp(linear.z(), 0.0f, 1.0f), 1.0f / 2.2f));
  };
  const Eigen::Vector3d sun = Renderer::sunDirection_W();
  const Eigen::Vector3f sky_ambient(0.32f, 0.36f, 0.42f);  // the scene shader's ambient for a +z normal
  const auto sun_gain = static_cast<float>(0.85 * std::max(sun.z(), 0.0));
  const Eigen::Vector3f line_rgb(0.20f, 0.24f, 0.20f);
  glUseProgram(prog);
  setVec3(prog, "u_eye_W", eye);
  setVec3(prog, "u_horizon", kHorizon);
  setVec3(prog, "u_grass_lit", display(kGroundRgb.cwiseProduct(sky_ambient) + sun_gain * kGroundRgb));
  setVec3(prog, "u_grass_shade", display(kGroundRgb.cwiseProduct(sky_ambient)));
  setVec3(prog, "u_line_lit", display(line_rgb.cwiseProduct(sky_ambient) + sun_gain * line_rgb));
  setVec3(prog, "u_line_shade", display(line_rgb.cwiseProduct(sky_ambient)));
}

}  // namespace

// From behind-left of a robot heading +x: the chase and side cameras see lit faces, shadows fall ahead.
Eigen::Vector3d Renderer::sunDirection_W() { return Eigen::Vector3d(-0.45, -0.30, 0.84).normalized(); }

Renderer::Renderer(int width, int height, int msaa_samples, int shadow_map_px)
    : context_(std::make_unique<EglContext>()), width_(width), height_(height), shadow_px_(shadow_map_px) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384) {
    throw RenderError("renderer size " + std::to_string(width) + "x" + std::to_string(height) + " is out of range");
  }
  if (shadow_map_px < 0) throw RenderError("shadow map size must be >= 0");
  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples_ = msaa_samples <= 1 ? 0 : std::min(msaa_samples, static_cast<int>(max_samples));

  createFrameTargets();
  if (shadow_px_ > 0) createShadowMap();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  checkGl("framebuffer setup");
  linkPrograms();
  glGenVertexArrays(1, &empty_vao_);
  // Six vertices of the patch of ground where shadows can fall, rewritten every frame (drawBackdrop).
  uploadInterleaved(std::vector<float>(36, 0.0f), footprint_vao_, footprint_vbo_);
  checkGl("renderer setup");
}

void Renderer::createFrameTargets() {
  // The frame: single-sample colour + depth, read back at the end. The background (ground, sky,
  // scenery) is drawn straight into it; the other meshes go to a multisampled layer of the same size,
  // used only inside their bounding rectangle on screen, resolved into a texture and composited.
  const auto renderbuffer = [&](unsigned& rb, int samples, GLenum format, GLenum attachment) {
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, width_, height_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
  };
  glGenFramebuffers(1, &frame_fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, frame_fbo_);
  renderbuffer(frame_color_, 0, GL_RGBA8, GL_COLOR_ATTACHMENT0);
  renderbuffer(frame_depth_, 0, GL_DEPTH24_STENCIL8, GL_DEPTH_STENCIL_ATTACHMENT);
  requireComplete("frame");
  if (samples_ > 0) {
    glGenFramebuffers(1, &msaa_fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo_);
    glGenTextures(1, &msaa_color_tex_);
    glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, msaa_color_tex_);
    glTexImage2DMultisample(GL_TEXTURE_2D_MULTISAMPLE, samples_, GL_RGBA8, width_, height_, GL_TRUE);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D_MULTISAMPLE, msaa_color_tex_, 0);
    renderbuffer(msaa_depth_, samples_, GL_DEPTH_COMPONENT24, GL_DEPTH_ATTACHMENT);
    requireComplete("multisampled layer");
  }
}

void Renderer::createShadowMap() {
  glGenTextures(1, &shadow_tex_);
  glBindTexture(GL_TEXTURE_2D, shadow_tex_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, shadow_px_, shadow_px_, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
               nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  glGenFramebuffers(1, &shadow_fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_tex_, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  requireComplete("shadow map");
  shadow_dirty_ = {0, 0, shadow_px_, shadow_px_};  // never cleared yet
}

void Renderer::linkPrograms() {
  std::string scene_fs = kSceneFsHead, ground_fs = kGroundFsHead, backdrop_fs = "#version 330 core\n";
  scene_fs += kShadowFn;
  scene_fs += kSceneFsMain;
  ground_fs += kShadowFn;
  ground_fs += kGridFn;
  ground_fs += kGroundFsMain;
  backdrop_fs += kGridFn;
  backdrop_fs += kBackdropGroundFsMain;
  scene_prog_ = link(kSceneVs, scene_fs.c_str(), "scene");
  ground_prog_ = link(kGroundVs, ground_fs.c_str(), "ground with shadows");
  depth_prog_ = link(kDepthVs, kDepthFs, "shadow depth");
  backdrop_prog_ = link(kBackdropVs, backdrop_fs.c_str(), "backdrop ground");
  sky_prog_ = link(kBackdropVs, kSkyFs, "sky");
  composite_prog_ = link(kCompositeVs, kCompositeFs, "composite");
}

Renderer::~Renderer() {
  // Delete GL objects while our context is current, then the context itself (member order).
  try {
    context_->makeCurrent();
  } catch (const RenderError&) {
    return;  // nothing can be freed without the context; the driver reclaims it with the context
  }
  for (auto& [path, parts] : meshes_) {
    for (GpuPart& p : parts) {
      glDeleteBuffers(1, &p.vbo);
      glDeleteVertexArrays(1, &p.vao);
    }
  }
  glDeleteVertexArrays(1, &empty_vao_);
  glDeleteProgram(backdrop_prog_);
  glDeleteProgram(sky_prog_);
  glDeleteProgram(depth_prog_);
  glDeleteProgram(scene_prog_);
  glDeleteProgram(ground_prog_);
  glDeleteBuffers(1, &footprint_vbo_);
  glDeleteVertexArrays(1, &footprint_vao_);
  glDeleteFramebuffers(1, &shadow_fbo_);
  glDeleteTextures(1, &shadow_tex_);
  glDeleteProgram(composite_prog_);
  glDeleteRenderbuffers(1, &msaa_depth_);
  glDeleteTextures(1, &msaa_color_tex_);
  glDeleteFramebuffers(1, &msaa_fbo_);
  glDeleteRenderbuffers(1, &frame_depth_);
  glDeleteRenderbuffers(1, &frame_color_);
  glDeleteFramebuffers(1, &frame_fbo_);
}

const std::vector<Renderer::GpuPart>& Renderer::mesh(const std::string& path) {
  if (auto it = meshes_.find(path); it != meshes_.end()) return it->second;
  std::vector<assets::MeshPart> parts;
  if (path == kUnitBoxMesh) {
    parts.push_back(unitBox());
  } else if (path.rfind(kKerfMeshPrefix, 0) == 0) {
    const std::string per_mille = path.substr(std::string(kKerfMeshPrefix).size());
    if (per_mille.empty() || per_mille.size() > 4 || per_mille.find_first_not_of("0123456789") != std::string::npos) {
      throw RenderError("unknown built-in mesh " + path);
    }
    parts.push_back(kerfSegment(std::min(std::stoi(per_mille), 1000) / 1000.0));
  } else {
    parts = assets::loadMeshFile(path);  // throws AssetError
  }
  std::vector<GpuPart> gpu;
  for (const assets::MeshPart& part : parts) {
    GpuPart g;
    g.name = part.name;
    const std::vector<float> data = flatTriangles(part);
    g.vertex_count = static_cast<int>(data.size() / 6);
    std::tie(g.lo, g.hi) = assets::partBounds(part);
    g.flat = !part.vertices_m.empty() && (g.hi - g.lo).minCoeff() < 1e-7;
    g.chunks = boundingChunks(part, g.lo, g.hi);
    uploadInterleaved(data, g.vao, g.vbo);
    gpu.push_back(g);
  }
  checkGl(("mesh upload of " + path).c_str());
  return meshes_.emplace(path, std::move(gpu)).first->second;
}

void Renderer::drawObjects(const Snapshot& snapshot, Pass pass, Layer layer, Flat flat) {
  const bool depth_only = pass == Pass::Shadow || pass == Pass::DepthOnly || pass == Pass::TranslucentDepth;
  const GLuint prog = depth_only ? depth_prog_ : scene_prog_;
  for (const MeshInstance& obj : snapshot.objects) {
    if (layer == Layer::Scenery && !obj.scenery) continue;
    if (layer == Layer::Objects && obj.scenery) continue;
    if (!(obj.alpha > 0.0f && obj.alpha <= 1.0f)) {
      throw RenderError(obj.mesh_path + ": alpha " + std::to_string(obj.alpha) + " is outside (0, 1]");
    }
    const bool translucent = obj.alpha < 1.0f;
    if (translucent != (pass == Pass::Translucent || pass == Pass::TranslucentDepth)) continue;  // shadows and depth: opaque meshes only
    const std::vector<GpuPart>& parts = mesh(obj.mesh_path);
    const Eigen::Matrix4d model = obj.pose_W.matrix();
    setMat4(prog, "u_model", model);
    if (prog == scene_prog_) {
      const Eigen::Matrix3f normal_mat = obj.pose_W.linear().inverse().transpose().cast<float>();
      glUniformMatrix3fv(loc(prog, "u_normal_mat"), 1, GL_FALSE, normal_mat.data());
      setVec3(prog, "u_rgb", obj.rgb);
      glUniform1f(loc(prog, "u_alpha"), obj.alpha);
    }
    bool drawn = false;
    for (const GpuPart& p : parts) {
      if (!obj.part.empty() && p.name != obj.part) continue;
      drawn = true;
      // A flat translucent part is one layer from any side: it needs no depth pass of its own.
      if (pass == Pass::TranslucentDepth && p.flat) continue;
      if (pass == Pass::Translucent && flat != Flat::Any && p.flat != (flat == Flat::Only)) continue;
      glBindVertexArray(p.vao);
      glDrawArrays(GL_TRIANGLES, 0, p.vertex_count);
    }
    if (!drawn) {
      std::string names;
      for (const GpuPart& p : parts) names += (names.empty() ? "" : ", ") + p.name;
      throw RenderError(obj.mesh_path + ": no part named '" + obj.part + "' (parts: " + names + ")");
    }
  }
}

void Renderer::drawBackdrop(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj,
                            const Eigen::Matrix4d& light_view_proj, const Eigen::Vector3f& eye) {
  // Shadows fall on the ground only inside the footprint of the casters' boxes swept along the sun
  // down to z = 0. That rectangle (a little wider, for the filter) is drawn first with the shadow
  // lookup and marks the stencil; the backdrop draws the rest of the plane in full sun.
  const GroundBox footprint = shadowFootprint(snapshot);
  if (footprint.x0 <= footprint.x1) drawShadowedGround(footprint, view_proj, light_view_proj, eye);
  glDepthFunc(GL_LEQUAL);  // the backdrop sits exactly at the far plane (depth 1), where the clear left it
  glDepthMask(GL_FALSE);
  glEnable(GL_CLIP_DISTANCE0);
  glBindVertexArray(empty_vao_);
  const Eigen::Matrix4d inv_view_proj = view_proj.inverse();
  setGroundUniforms(backdrop_prog_, eye);
  setMat4(backdrop_prog_, "u_inv_view_proj", inv_view_proj);
  glUniform1f(loc(backdrop_prog_, "u_side"), -1.0f);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_STENCIL_TEST);  // the shadowed patch is ground: the sky needs no test
  glUseProgram(sky_prog_);
  setMat4(sky_prog_, "u_inv_view_proj", inv_view_proj);
  setVec3(sky_prog_, "u_eye_W", eye);
  setVec3(sky_prog_, "u_horizon", kHorizon);
  glUniform1f(loc(sky_prog_, "u_side"), 1.0f);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_CLIP_DISTANCE0);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_STENCIL_TEST);
}

Renderer::GroundBox Renderer::shadowFootprint(const Snapshot& snapshot) const {
  const Eigen::Vector3d sun = sunDirection_W();
  GroundBox b;
  if (shadow_px_ <= 0 || sun.z() <= 0.05) return b;
  for (const MeshInstance& obj : snapshot.objects) {
    if (obj.alpha < 1.0f) continue;  // translucent meshes cast no shadow
    for (const GpuPart& p : meshes_.at(obj.mesh_path)) {
      if (!obj.part.empty() && p.name != obj.part) continue;
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d w = obj.pose_W * boxCorner(p.lo, p.hi, corner);
        const Eigen::Vector3d on_ground = w - std::max(w.z(), 0.0) / sun.z() * sun;
        for (const Eigen::Vector3d* q : {&w, &on_ground}) {
          b.x0 = std::min(b.x0, q->x());
          b.x1 = std::max(b.x1, q->x());
          b.y0 = std::min(b.y0, q->y());
          b.y1 = std::max(b.y1, q->y());
        }
      }
    }
  }
  return b;
}

void Renderer::drawShadowedGround(const GroundBox& footprint, const Eigen::Matrix4d& view_proj,
                                  const Eigen::Matrix4d& light_view_proj, const Eigen::Vector3f& eye) {
  const double m = 0.05;
  const auto X0 = static_cast<float>(footprint.x0 - m), X1 = static_cast<float>(footprint.x1 + m);
  const auto Y0 = static_cast<float>(footprint.y0 - m), Y1 = static_cast<float>(footprint.y1 + m);
  const std::array<float, 36> quad{X0, Y0, 0, 0, 0, 1, X1, Y0, 0, 0, 0, 1, X1, Y1, 0, 0, 0, 1,
                                   X0, Y0, 0, 0, 0, 1, X1, Y1, 0, 0, 0, 1, X0, Y1, 0, 0, 0, 1};
  glBindBuffer(GL_ARRAY_BUFFER, footprint_vbo_);
  glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(sizeof(quad)), quad.data());
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_ALWAYS, 1, 0xFF);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  setGroundUniforms(ground_prog_, eye);
  setMat4(ground_prog_, "u_view_proj", view_proj);
  setMat4(ground_prog_, "u_light_view_proj", light_view_proj);
  glUniform1i(loc(ground_prog_, "u_shadows"), 1);
  glUniform1i(loc(ground_prog_, "u_shadow_map"), 0);
  glBindVertexArray(footprint_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 6);
  glStencilFunc(GL_NOTEQUAL, 1, 0xFF);
  glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
}

void Renderer::drawTranslucent(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj, Layer layer,
                               bool premultiplied_target) {
  // Over everything opaque. Closed meshes: first their depth alone, then their colour where the
  // depth is theirs: each pixel blends only the nearest translucent surface once, so a closed disc
  // does not stack its top and bottom faces. Flat ones (a blur disc) are one layer anyway and are
  // blended straight. The second draw meets exactly the depths of the first. Into the object layer, which holds colour premultiplied by coverage,
  // the alpha channel accumulates coverage as well.
  glUseProgram(depth_prog_);  // computes gl_Position exactly as the scene program (both invariant)
  setMat4(depth_prog_, "u_light_view_proj", view_proj);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  drawObjects(snapshot, Pass::TranslucentDepth, layer);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glUseProgram(scene_prog_);
  glUniform1i(loc(scene_prog_, "u_shadows"), 0);  // a faint blur disc needs no shadow lookups
  glDepthMask(GL_FALSE);
  glDepthFunc(GL_EQUAL);
  glEnable(GL_BLEND);
  if (premultiplied_target) {
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  } else {
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  }
  drawObjects(snapshot, Pass::Translucent, layer, Flat::Not);
  glDepthFunc(GL_LESS);  // flat ones: one layer each, tested against the depth, writing none
  drawObjects(snapshot, Pass::Translucent, layer, Flat::Only);
  glUniform1i(loc(scene_prog_, "u_shadows"), shadow_px_ > 0 ? 1 : 0);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  checkGl("translucent pass");
}

std::optional<Renderer::Rect> Renderer::pixelBox(const Eigen::Isometry3d& pose_W, const Eigen::Vector3d& lo,
                                                const Eigen::Vector3d& hi, const Eigen::Matrix4d& view_proj, int width,
                                                int height) {
  // The pixel rectangle of the box's eight corners, 2 px wider (antialiased edges, filtered
  // lookups), clamped to the target (empty when off it); none when a corner is behind the near plane.
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector4d clip = view_proj * (pose_W * boxCorner(lo, hi, corner)).homogeneous();
    if (clip.w() < 0.03) return std::nullopt;
    const double x = (clip.x() / clip.w() * 0.5 + 0.5) * width, y = (clip.y() / clip.w() * 0.5 + 0.5) * height;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  // Clamped in double first: a box far off screen must not overflow int.
  const auto px = [](double v, int top) { return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(top))); };
  const int ix0 = px(std::floor(x0) - 2, width), iy0 = px(std::floor(y0) - 2, height);
  const int ix1 = px(std::ceil(x1) + 2, width), iy1 = px(std::ceil(y1) + 2, height);
  return Rect{ix0, iy0, std::max(ix1 - ix0, 0), std::max(iy1 - iy0, 0)};
}

Renderer::Rect Renderer::casterRect(const Snapshot& snapshot, const Eigen::Matrix4d& light_view_proj) {
  // The texels of the sun's map that the opaque meshes' boxes can cover (the light's projection is
  // orthographic: no corner is ever behind it, but a box that were gets the whole map).
  int x0 = shadow_px_, y0 = shadow_px_, x1 = 0, y1 = 0;
  for (const MeshInstance& obj : snapshot.objects) {
    if (obj.alpha < 1.0f) continue;
    for (const GpuPart& p : meshes_.at(obj.mesh_path)) {
      if (!obj.part.empty() && p.name != obj.part) continue;
      const std::optional<Rect> r = pixelBox(obj.pose_W, p.lo, p.hi, light_view_proj, shadow_px_, shadow_px_);
      if (!r) return {0, 0, shadow_px_, shadow_px_};
      if (r->w == 0 || r->h == 0) continue;
      x0 = std::min(x0, r->x);
      y0 = std::min(y0, r->y);
      x1 = std::max(x1, r->x + r->w);
      y1 = std::max(y1, r->y + r->h);
    }
  }
  return x1 > x0 && y1 > y0 ? Rect{x0, y0, x1 - x0, y1 - y0} : Rect{};
}

std::vector<Renderer::Rect> Renderer::objectRects(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj) {
  // One screen rectangle per piece of every non-scenery part, 2 px wider for the antialiased edge;
  // then rectangles are merged, cheapest first, while a merge adds little area (under a tenth of
  // the union) or more than three are left: each costs a pass over every mesh, and on a CPU GL a
  // pass's draw calls cost about what a tenth of the frame's pixels do. The whole frame when any
  // box reaches behind the eye.
  constexpr std::size_t kMaxRects = 3;
  std::vector<Rect> rects;
  for (const MeshInstance& obj : snapshot.objects) {
    if (obj.scenery) continue;
    for (const GpuPart& p : meshes_.at(obj.mesh_path)) {
      if (!obj.part.empty() && p.name != obj.part) continue;
      for (const auto& [lo, hi] : p.chunks) {
        const std::optional<Rect> r = pixelBox(obj.pose_W, lo, hi, view_proj, width_, height_);
        if (!r) return {Rect{0, 0, width_, height_}};
        if (r->w > 0 && r->h > 0) rects.push_back(*r);
      }
    }
  }
  const auto area = [](const Rect& r) { return static_cast<double>(r.w) * r.h; };
  const auto unite = [](const Rect& a, const Rect& b) {
    const int x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
    const int x1 = std::max(a.x + a.w, b.x + b.w), y1 = std::max(a.y + a.h, b.y + b.h);
    return Rect{x0, y0, x1 - x0, y1 - y0};
  };
  const auto overlap = [](const Rect& a, const Rect& b) {
    const int w = std::min(a.x + a.w, b.x + b.w) - std::max(a.x, b.x), h = std::min(a.y + a.h, b.y + b.h) - std::max(a.y, b.y);
    return w > 0 && h > 0 ? static_cast<double>(w) * h : 0.0;
  };
  for (;;) {
    double best = 1e300;
    std::size_t bi = 0, bj = 0;
    for (std::size_t i = 0; i < rects.size(); ++i) {
      for (std::size_t j = i + 1; j < rects.size(); ++j) {
        const Rect u = unite(rects[i], rects[j]);
        const double added = area(u) - (area(rects[i]) + area(rects[j]) - overlap(rects[i], rects[j]));
        if (added < best) {
          best = added;
          bi = i;
          bj = j;
        }
      }
    }
    if (rects.size() < 2 || (best > 0.1 * area(unite(rects[bi], rects[bj])) && rects.size() <= kMaxRects)) break;
    rects[bi] = unite(rects[bi], rects[bj]);
    rects.erase(rects.begin() + static_cast<std::ptrdiff_t>(bj));
  }
  return rects;
}

cv::Mat Renderer::render(const Snapshot& snapshot, const CameraPose& camera) {
  cv::Mat frame;
  render(snapshot, camera, frame);
  return frame;
}

void Renderer::render(const Snapshot& snapshot, const CameraPose& camera, cv::Mat& out) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  context_->makeCurrent();
  // Load every mesh before drawing, so a bad asset fails before any GL state is half set.
  for (const MeshInstance& obj : snapshot.objects) mesh(obj.mesh_path);
  const Eigen::Matrix4d light_view_proj = sunViewProj(snapshot.focus_W_m);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  if (shadow_px_ > 0) drawShadowMap(snapshot, light_view_proj);
  const Eigen::Matrix4d view_proj = cameraViewProj(camera);
  const Eigen::Vector3f eye = camera.eye.cast<float>();
  drawBackground(snapshot, view_proj, light_view_proj, eye);
  if (samples_ == 0) {
    drawTranslucent(snapshot, view_proj, Layer::All, false);
  } else {
    drawObjectLayer(snapshot, view_proj);
  }
  glFinish();  // the readback would wait for this anyway; finishing here only splits the timing
  const Clock::time_point t1 = Clock::now();
  readBack(out);
  const Clock::time_point t2 = Clock::now();
  timings_.draw_s = std::chrono::duration<double>(t1 - t0).count();
  timings_.readback_s = std::chrono::duration<double>(t2 - t1).count();
}

Eigen::Matrix4d Renderer::sunViewProj(const Eigen::Vector3d& focus_W) {
  // The sun's view: an orthographic box around the robot, 30 m up the sun direction.
  const Eigen::Vector3d sun = sunDirection_W();
  const Eigen::Vector3d c = focus_W;
  const Eigen::Matrix4d light_view = lookAt(c + 30.0 * sun, c, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix4d light_proj = orthographic(-kShadowHalf_m, kShadowHalf_m, -kShadowHalf_m, kShadowHalf_m, 1.0, 60.0);
  return light_proj * light_view;
}

Eigen::Matrix4d Renderer::cameraViewProj(const CameraPose& camera) const {
  const double aspect = static_cast<double>(width_) / height_;
  const Eigen::Matrix4d view = lookAt(camera.eye, camera.target, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix4d proj = perspective(camera.fov_y_rad, aspect, 0.03, 500.0);
  return proj * view;
}

void Renderer::drawShadowMap(const Snapshot& snapshot, const Eigen::Matrix4d& light_view_proj) {
  // Only the texels the casters cover change, so only those of this frame and the last are
  // cleared: outside them the map already holds the far plane.
  const Rect cur = casterRect(snapshot, light_view_proj);
  const Rect& prev = shadow_dirty_;
  const int cx0 = std::min(cur.w > 0 ? cur.x : prev.x, prev.w > 0 ? prev.x : cur.x);
  const int cy0 = std::min(cur.w > 0 ? cur.y : prev.y, prev.w > 0 ? prev.y : cur.y);
  const int cx1 = std::max(cur.w > 0 ? cur.x + cur.w : 0, prev.w > 0 ? prev.x + prev.w : 0);
  const int cy1 = std::max(cur.w > 0 ? cur.y + cur.h : 0, prev.w > 0 ? prev.y + prev.h : 0);
  glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo_);
  glViewport(0, 0, shadow_px_, shadow_px_);
  glEnable(GL_SCISSOR_TEST);
  glScissor(cx0, cy0, std::max(cx1 - cx0, 0), std::max(cy1 - cy0, 0));
  glClear(GL_DEPTH_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
  shadow_dirty_ = cur;
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(2.0f, 4.0f);  // slope-scaled bias against shadow acne on lit faces
  glUseProgram(depth_prog_);
  setMat4(depth_prog_, "u_light_view_proj", light_view_proj);
  drawObjects(snapshot, Pass::Shadow, Layer::All);
  glDisable(GL_POLYGON_OFFSET_FILL);
  checkGl("shadow pass");
}

void Renderer::drawBackground(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj,
                              const Eigen::Matrix4d& light_view_proj, const Eigen::Vector3f& eye) {
  // Single-sampled, into the frame: scenery, the ground, the sky where nothing is (without
  // multisampling, every opaque mesh).
  glBindFramebuffer(GL_FRAMEBUFFER, frame_fbo_);
  glViewport(0, 0, width_, height_);
  // Depth and stencil only: every pixel's colour is drawn below (the scenery, else the ground or
  // the sky of the backdrop), so clearing it would be a pass over the frame for nothing.
  glClearStencil(0);
  glClear(GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glUseProgram(scene_prog_);
  setMat4(scene_prog_, "u_view_proj", view_proj);
  setMat4(scene_prog_, "u_light_view_proj", light_view_proj);
  setVec3(scene_prog_, "u_sun_W", sunDirection_W().cast<float>());
  setVec3(scene_prog_, "u_eye_W", eye);
  setVec3(scene_prog_, "u_horizon", kHorizon);
  glUniform1i(loc(scene_prog_, "u_shadows"), shadow_px_ > 0 ? 1 : 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, shadow_tex_);
  glUniform1i(loc(scene_prog_, "u_shadow_map"), 0);
  const Layer background = samples_ > 0 ? Layer::Scenery : Layer::All;
  drawObjects(snapshot, Pass::Opaque, background);
  drawBackdrop(snapshot, view_proj, light_view_proj, eye);
  checkGl("background");
}

void Renderer::drawObjectLayer(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj) {
  // The other meshes, multisampled, inside their rectangles, one at a time, each laid over the
  // frame by its coverage. Rectangles may overlap: bit 2 of the frame's stencil marks what is laid
  // already, so nothing is laid twice.
  glEnable(GL_SCISSOR_TEST);
  glEnable(GL_STENCIL_TEST);
  glStencilMask(2);
  for (const Rect& r : objectRects(snapshot, view_proj)) {
    drawObjectRect(snapshot, view_proj, r);
    compositeObjectRect();
  }
  glStencilMask(0xFF);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_SCISSOR_TEST);
  glEnable(GL_DEPTH_TEST);
}

void Renderer::drawObjectRect(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj, const Rect& r) {
  // The scenery's depth first (depth only, so the meshes hide behind the tree as they should), then
  // the meshes over transparent black.
  glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo_);
  glEnable(GL_DEPTH_TEST);
  glStencilFunc(GL_ALWAYS, 0, 0);
  glScissor(r.x, r.y, r.w, r.h);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glUseProgram(depth_prog_);
  setMat4(depth_prog_, "u_light_view_proj", view_proj);  // the depth program, with the camera's matrix
  drawObjects(snapshot, Pass::DepthOnly, Layer::Scenery);  // not the ground: nothing goes below it
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glUseProgram(scene_prog_);
  drawObjects(snapshot, Pass::Opaque, Layer::Objects);
  drawTranslucent(snapshot, view_proj, Layer::Objects, true);
  checkGl("object layer");
}

void Renderer::compositeObjectRect() {
  // Inside the scissor set by drawObjectRect, where the stencil's bit 2 is not yet set.
  glBindFramebuffer(GL_FRAMEBUFFER, frame_fbo_);
  glDisable(GL_DEPTH_TEST);
  glStencilFunc(GL_NOTEQUAL, 2, 2);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glUseProgram(composite_prog_);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, msaa_color_tex_);
  glUniform1i(loc(composite_prog_, "u_layer"), 1);
  glUniform1i(loc(composite_prog_, "u_samples"), samples_);
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_BLEND);
  glActiveTexture(GL_TEXTURE0);
  glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
  checkGl("composite");
}

void Renderer::readBack(cv::Mat& out) {
  // GL rows start at the bottom: flip to top-first. Both buffers are reused: at 1280x720 a fresh
  // 2.7 MB image per frame is a fresh mapping whose pages the kernel zeroes on first touch.
  glBindFramebuffer(GL_READ_FRAMEBUFFER, frame_fbo_);
  readback_.create(height_, width_, CV_8UC3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_BGR, GL_UNSIGNED_BYTE, readback_.data);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glBindVertexArray(0);
  checkGl("readback");
  out.create(height_, width_, CV_8UC3);
  cv::flip(readback_, out, 0);
}

}  // namespace skyprune::render
