// Off-screen OpenGL 3.3 core renderer of a Snapshot: sky gradient, a ground plane with a grid,
// the snapshot's meshes lit by a sun (Blinn-Phong) with a shadow map, translucent meshes blended
// last, multisampled, read back into an OpenCV BGR image. Owns its own headless EGL context (see
// egl_context.h).
//
// Pass order, chosen for CPU GLs (llvmpipe), which are bound by per-pixel work: the sun's depth map;
// the background single-sampled (scenery meshes such as the tree, the ground on its own short
// shader, the sky at the far plane only where nothing else is); then the other meshes (robot,
// branch pieces) multisampled, but only inside up to three rectangles of the screen that cover
// them, and composited over the background by their coverage (the composite resolves the samples). With the depth test ahead of shading, each
// pixel is shaded about once, and multisampling costs in proportion to the robot's share of the
// frame rather than to the frame. The background's own edges (ground grid, horizon) are smooth by
// construction; the scenery's silhouettes are the only single-sampled mesh edges.
//
// GL entry points: the core functions are called directly (GL_GLEXT_PROTOTYPES) and resolved at link
// time against glvnd's libOpenGL, which exports every core entry point up to GL 4.5; no loader needed.
#pragma once

#include "render/camera.h"
#include "render/egl_context.h"
#include "render/render_error.h"
#include "render/snapshot.h"

#include <opencv2/core.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace skyprune::render {

class Renderer {
 public:
  /// width, height in pixels (>= 1); msaa_samples <= 1 disables multisampling and larger values are
  /// clamped to what the GL offers; shadow_map_px is the side of the square sun depth map, 0 = no shadows.
  /// Throws RenderError (no EGL/GL, bad sizes).
  Renderer(int width, int height, int msaa_samples = 4, int shadow_map_px = 2048);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws the snapshot from the camera. Returns width x height, CV_8UC3 BGR, top row first.
  /// Meshes are loaded on first use and cached by path. Throws assets::AssetError for a mesh that
  /// cannot be read, RenderError for an unknown part name or a GL failure.
  /// Deterministic: the same snapshot and camera give the same pixels.
  cv::Mat render(const Snapshot& snapshot, const CameraPose& camera);
  /// The same into out, which is reused when it already is width x height CV_8UC3 (and otherwise
  /// allocated): a video draws every frame into a recycled buffer and touches no new memory. out
  /// must not share its pixels with another image the caller still reads.
  void render(const Snapshot& snapshot, const CameraPose& camera, cv::Mat& out);

  int width() const { return width_; }
  int height() const { return height_; }
  int msaaSamples() const { return samples_; }
  /// Chosen EGL device and GL renderer, for logs.
  const std::string& description() const { return context_->description(); }

  /// Wall time of the last render() call, split: drawing (shadow + scene, until the GL finished) and
  /// resolve + readback + flip. For benchmarks and logs only; it does not affect the pixels.
  struct Timings {
    double draw_s = 0, readback_s = 0;
  };
  const Timings& lastTimings() const { return timings_; }

  /// Sun direction in W (unit, pointing towards the sun).
  static Eigen::Vector3d sunDirection_W();

 private:
  struct GpuPart {
    std::string name;
    unsigned vao = 0, vbo = 0;
    int vertex_count = 0;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);  ///< file frame
    bool flat = false;  ///< all vertices in one axis plane of the file frame
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> chunks;  ///< boxes of its pieces (long parts: several)
  };
  /// A rectangle of the frame in GL pixels (origin bottom left).
  struct Rect {
    int x = 0, y = 0, w = 0, h = 0;
  };
  /// A box of the ground plane, in W (x0 > x1 when empty).
  struct GroundBox {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  };
  enum class Pass { Shadow, DepthOnly, Opaque, Translucent, TranslucentDepth };
  enum class Layer { All, Scenery, Objects };
  enum class Flat { Any, Not, Only };  ///< which translucent parts a Translucent pass draws
  // Setup, in the constructor's order: the frame (and the multisampled layer), the sun's depth
  // map (with shadows), the shader programs.
  void createFrameTargets();
  void createShadowMap();
  void linkPrograms();

  // The stages of render(), in their order.
  /// The sun's view and projection: an orthographic box around focus_W, 30 m up the sun direction.
  static Eigen::Matrix4d sunViewProj(const Eigen::Vector3d& focus_W);
  /// The sun's depth map: clears what the casters covered last frame or cover now, draws them.
  void drawShadowMap(const Snapshot& snapshot, const Eigen::Matrix4d& light_view_proj);
  Eigen::Matrix4d cameraViewProj(const CameraPose& camera) const;
  /// Single-sampled into the frame: scenery (without multisampling, every opaque mesh), ground, sky.
  void drawBackground(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj,
                      const Eigen::Matrix4d& light_view_proj, const Eigen::Vector3f& eye);
  /// The non-scenery meshes, multisampled inside objectRects, composited over the frame.
  void drawObjectLayer(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj);
  /// One rectangle of the multisampled layer: the scenery's depth, then the meshes over transparent black.
  void drawObjectRect(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj, const Rect& r);
  /// Lays the layer's rectangle (the scissor) over the frame by its coverage, once per pixel.
  void compositeObjectRect();
  /// The frame, top row first, into out (see render).
  void readBack(cv::Mat& out);

  const std::vector<GpuPart>& mesh(const std::string& path);
  /// Shadow: opaque meshes into the sun's depth map; DepthOnly and TranslucentDepth: the opaque or
  /// translucent meshes' depth for the depth program's matrix; Opaque and Translucent: the lit meshes
  /// of that kind. Only the meshes of the layer (scenery, the others, or all).
  void drawObjects(const Snapshot& snapshot, Pass pass, Layer layer, Flat flat = Flat::Any);
  /// Ground and sky behind everything drawn so far (see kBackdropVs in the source).
  void drawBackdrop(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj, const Eigen::Matrix4d& light_view_proj,
                    const Eigen::Vector3f& eye);
  /// Where shadows can fall on the ground: the opaque meshes' boxes swept along the sun down to z = 0
  /// (empty without shadows or with the sun low).
  GroundBox shadowFootprint(const Snapshot& snapshot) const;
  /// The footprint (a little wider, for the filter) with the shadow lookup, marked in the stencil.
  void drawShadowedGround(const GroundBox& footprint, const Eigen::Matrix4d& view_proj,
                          const Eigen::Matrix4d& light_view_proj, const Eigen::Vector3f& eye);
  void drawTranslucent(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj, Layer layer, bool premultiplied_target);
  /// Rectangles of the frame that cover the non-scenery meshes, for the multisampled layer.
  std::vector<Rect> objectRects(const Snapshot& snapshot, const Eigen::Matrix4d& view_proj);
  /// Pixel rectangle of a box [lo, hi] placed at pose_W (see the source); none if it reaches behind the eye.
  static std::optional<Rect> pixelBox(const Eigen::Isometry3d& pose_W, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                      const Eigen::Matrix4d& view_proj, int width, int height);
  /// Texels of the sun's map the opaque meshes can cover.
  Rect casterRect(const Snapshot& snapshot, const Eigen::Matrix4d& light_view_proj);

  std::unique_ptr<EglContext> context_;
  int width_, height_, samples_ = 0, shadow_px_;
  unsigned frame_fbo_ = 0, frame_color_ = 0, frame_depth_ = 0;
  unsigned msaa_fbo_ = 0, msaa_color_tex_ = 0, msaa_depth_ = 0;
  unsigned shadow_fbo_ = 0, shadow_tex_ = 0;
  unsigned scene_prog_ = 0, ground_prog_ = 0, depth_prog_ = 0, backdrop_prog_ = 0, sky_prog_ = 0, composite_prog_ = 0;
  unsigned empty_vao_ = 0, footprint_vao_ = 0, footprint_vbo_ = 0;
  std::map<std::string, std::vector<GpuPart>> meshes_;
  Timings timings_;
  cv::Mat readback_;  ///< glReadPixels' rows, bottom first, reused from frame to frame
  Rect shadow_dirty_;  ///< texels of the sun's map not at the far plane (set in the constructor: all)
};

}  // namespace skyprune::render
