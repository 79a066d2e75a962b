#include "render/renderer.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace swarmfuse::render {
namespace {

uint64_t Mix(uint64_t x) {  // splitmix64's finalizer
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

void DrawMesh(const Mesh& m, size_t first, size_t count) {
  if (count == 0) return;
  glVertexPointer(3, GL_FLOAT, 0, m.xyz.data());
  glNormalPointer(GL_FLOAT, 0, m.normal.data());
  glColorPointer(3, GL_FLOAT, 0, m.rgb.data());
  if (!m.uv.empty()) glTexCoordPointer(2, GL_FLOAT, 0, m.uv.data());
  glDrawArrays(GL_TRIANGLES, static_cast<GLint>(first), static_cast<GLsizei>(count));
}

void LoadIsometry(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d M = T.matrix();  // column-major, as OpenGL wants
  glMultMatrixd(M.data());
}

}  // namespace

struct Renderer::Gl {
  OSMesaContext ctx = nullptr;
  std::vector<uint8_t> buffer;
  GLuint textures[2] = {0, 0};
};

CameraModel ScaledCamera(const CameraModel& full, int width) {
  CameraModel c = full;
  const double s = static_cast<double>(width) / full.width;
  c.fx = full.fx * s;
  c.fy = full.fy * s;
  c.width = width;
  c.height = std::max(16, static_cast<int>(std::lround(full.height * s / 16.0)) * 16);
  c.cx = 0.5 * c.width - 0.5;  // the image centre in pixel-index coordinates
  c.cy = 0.5 * c.height - 0.5;
  return c;
}

Renderer::Renderer(const RenderOptions& opts, const CameraModel& camera, Room room, uint64_t seed)
    : opts_(opts),
      camera_(camera),
      room_(std::move(room)),
      drone_(MakeQuadrotor(opts.drone)),
      seed_(seed),
      gl_(std::make_unique<Gl>()) {
  const int w = camera_.width, h = camera_.height;
  if (w <= 0 || h <= 0) throw std::runtime_error("Renderer: camera width and height must be > 0");
  // llvmpipe's thread count is read from the environment when its first
  // context is made; one thread measured faster than two on 2 busy cores.
  if (opts_.gl_threads > 0) setenv("LP_NUM_THREADS", std::to_string(opts_.gl_threads).c_str(), 0);
  gl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!gl_->ctx) throw std::runtime_error("Renderer: OSMesaCreateContextExt failed");
  gl_->buffer.resize(static_cast<size_t>(w) * h * 4);
  if (!OSMesaMakeCurrent(gl_->ctx, gl_->buffer.data(), GL_UNSIGNED_BYTE, w, h)) {
    OSMesaDestroyContext(gl_->ctx);
    throw std::runtime_error("Renderer: OSMesaMakeCurrent failed");
  }
  glGenTextures(2, gl_->textures);
  const std::vector<uint8_t>* tex[2] = {&room_.wall_texture, &room_.floor_texture};
  for (int k = 0; k < 2; ++k) {
    glBindTexture(GL_TEXTURE_2D, gl_->textures[k]);
    glTexParameteri(GL_TEXTURE_2D, GL_GENERATE_MIPMAP, GL_TRUE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, room_.texture_size_px, room_.texture_size_px, 0, GL_RGB,
                 GL_UNSIGNED_BYTE, tex[k]->data());
  }
  rgba_.create(h, w, CV_8UC4);
  zbuf_.create(h, w, CV_32FC1);
  metric_.create(h, w, CV_32FC1);
  // Noise banks twice the image size: each image reads them at a random
  // offset, which costs no draws per pixel.
  cv::RNG rng(Mix(seed ^ 0x5eed));
  color_noise_.create(2 * h, w, CV_16SC3);
  rng.fill(color_noise_, cv::RNG::NORMAL, 0.0, opts_.pixel_noise_std);
  depth_noise_.create(2 * h, w, CV_32FC1);
  rng.fill(depth_noise_, cv::RNG::NORMAL, 0.0, 1.0);
  hole_draw_.create(2 * h, w, CV_8UC1);
  rng.fill(hole_draw_, cv::RNG::UNIFORM, 0, 256);
}

Renderer::~Renderer() {
  if (gl_ && gl_->ctx) {
    OSMesaMakeCurrent(gl_->ctx, gl_->buffer.data(), GL_UNSIGNED_BYTE, camera_.width,
                      camera_.height);
    glDeleteTextures(2, gl_->textures);
    OSMesaDestroyContext(gl_->ctx);
  }
}

Eigen::Isometry3d Renderer::CameraFromWorld(const DronePose& o) const {
  Eigen::Isometry3d T_wb = Eigen::Isometry3d::Identity();
  T_wb.linear() = o.q.normalized().toRotationMatrix();
  T_wb.translation() = o.p;
  Eigen::Isometry3d T_bc = Eigen::Isometry3d::Identity();
  T_bc.linear() = camera_.q_body_camera.normalized().toRotationMatrix();
  T_bc.translation() = camera_.p_body_camera;
  return (T_wb * T_bc).inverse();
}

void Renderer::DrawScene(size_t observer, const std::vector<DronePose>& poses, double light,
                         uint64_t frame) {
  const int w = camera_.width, h = camera_.height;
  const double n = opts_.near_m, f = opts_.far_m;
  // Pinhole intrinsics as a GL projection (camera x right, y down, z ahead;
  // GL eye x right, y up, z back; pixel i's centre at window x = i + 0.5).
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * camera_.fx / w;
  P(0, 2) = 1.0 - 2.0 * (camera_.cx + 0.5) / w;
  P(1, 1) = 2.0 * camera_.fy / h;
  P(1, 2) = 2.0 * (camera_.cy + 0.5) / h - 1.0;
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = -1.0;
  glViewport(0, 0, w, h);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(P.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  const Eigen::Vector3d flip(1.0, -1.0, -1.0);
  glScaled(flip.x(), flip.y(), flip.z());
  LoadIsometry(CameraFromWorld(poses[observer]));

  glClearColor(0.f, 0.f, 0.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  // The light turns slowly with the frame.
  const double a = 0.005 * static_cast<double>(frame) + 1.3 * observer;
  const GLfloat dir[4] = {float(std::cos(a)), float(std::sin(a)), 1.5f, 0.0f};
  const GLfloat diffuse[4] = {float(0.8 * light), float(0.8 * light), float(0.75 * light), 1.f};
  const GLfloat ambient[4] = {float(0.45 * light), float(0.45 * light), float(0.45 * light), 1.f};
  glLightfv(GL_LIGHT0, GL_POSITION, dir);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
  glLightfv(GL_LIGHT0, GL_AMBIENT, ambient);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);

  glEnable(GL_TEXTURE_2D);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  glEnableClientState(GL_TEXTURE_COORD_ARRAY);
  glBindTexture(GL_TEXTURE_2D, gl_->textures[0]);
  DrawMesh(room_.surfaces, 0, room_.wall_vertices);
  glBindTexture(GL_TEXTURE_2D, gl_->textures[1]);
  DrawMesh(room_.surfaces, room_.wall_vertices, room_.surfaces.vertices() - room_.wall_vertices);
  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
  glDisable(GL_TEXTURE_2D);
  DrawMesh(room_.clutter, 0, room_.clutter.vertices());
  for (size_t j = 0; j < poses.size(); ++j) {
    if (j == observer) continue;
    glPushMatrix();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = poses[j].q.normalized().toRotationMatrix();
    T.translation() = poses[j].p;
    LoadIsometry(T);
    DrawMesh(drone_, 0, drone_.vertices());
    glPopMatrix();
  }
  glFinish();
}

void Renderer::Render(size_t observer, const std::vector<DronePose>& poses, uint64_t frame,
                      RenderedImage* out) {
  if (observer >= poses.size()) throw std::out_of_range("Renderer::Render: observer out of range");
  if (!OSMesaMakeCurrent(gl_->ctx, gl_->buffer.data(), GL_UNSIGNED_BYTE, camera_.width,
                         camera_.height)) {
    throw std::runtime_error("Renderer: OSMesaMakeCurrent failed");
  }
  cv::RNG rng(Mix(seed_ ^ Mix(observer * 0x100000001b3ULL ^ Mix(frame))));
  // Light and exposure drift slowly (periods of ~20 s and ~13 s at 20 Hz,
  // phases per observer and seed): a camera's auto-exposure does not jump
  // between consecutive images, and the trackers rely on that.
  cv::RNG phase(Mix(seed_ ^ Mix(observer + 1)));
  const double s1 = 0.5 + 0.5 * std::sin(frame * 2.0 * M_PI / 400.0 + phase.uniform(0.0, 6.3));
  const double s2 = 0.5 + 0.5 * std::sin(frame * 2.0 * M_PI / 260.0 + phase.uniform(0.0, 6.3));
  const double light = opts_.light_min + s1 * (opts_.light_max - opts_.light_min);
  const double exposure = opts_.exposure_min + s2 * (opts_.exposure_max - opts_.exposure_min);
  DrawScene(observer, poses, light, frame);
  FinishDepth(rng, out);
  FinishColor(rng, exposure, out);
  ComputeBoxes(observer, poses, out);
}

void Renderer::FinishColor(cv::RNG& rng, double exposure, RenderedImage* out) {
  // OSMesa's buffer has its first row at the bottom.
  const cv::Mat gl(camera_.height, camera_.width, CV_8UC4, gl_->buffer.data());
  cv::flip(gl, rgba_, 0);
  cv::cvtColor(rgba_, out->color, cv::COLOR_RGBA2BGR);
  out->color.convertTo(out->color, CV_8UC3, exposure);
  const int offset = rng.uniform(0, color_noise_.rows / 2);
  cv::add(out->color, color_noise_.rowRange(offset, offset + camera_.height), out->color,
          cv::noArray(), CV_8UC3);
}

void Renderer::FinishDepth(cv::RNG& rng, RenderedImage* out) {
  const int w = camera_.width, h = camera_.height;
  glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, zbuf_.data);
  const double n = opts_.near_m, f = opts_.far_m;
  const double k = opts_.disparity_std_px / (opts_.depth_focal_px * opts_.baseline_m);
  // Noise and holes come from the banks at a random offset per image.
  const size_t pixels = static_cast<size_t>(w) * h;
  const float* g = depth_noise_.ptr<float>() + rng.uniform(0, static_cast<int>(pixels));
  const uint8_t* hole = hole_draw_.ptr<uint8_t>() + rng.uniform(0, static_cast<int>(pixels));
  const int hole_below = static_cast<int>(std::lround(opts_.hole_rate * 256.0));
  out->depth.create(h, w, CV_16UC1);
  for (int r = 0; r < h; ++r, g += w, hole += w) {
    const float* zb = zbuf_.ptr<float>(h - 1 - r);
    float* m = metric_.ptr<float>(r);
    uint16_t* d = out->depth.ptr<uint16_t>(r);
    for (int c = 0; c < w; ++c) {
      const double ndc = 2.0 * zb[c] - 1.0;
      const double z = 2.0 * f * n / (f + n - ndc * (f - n));
      m[c] = static_cast<float>(z);
      const double zn = z + k * z * z * g[c];
      const bool valid =
          hole[c] >= hole_below && zn >= opts_.depth_min_m && zn <= opts_.depth_max_m;
      d[c] = valid ? static_cast<uint16_t>(std::lround(zn * 1000.0)) : 0;
    }
  }
}

void Renderer::ComputeBoxes(size_t observer, const std::vector<DronePose>& poses,
                            RenderedImage* out) const {
  out->boxes.clear();
  const Eigen::Isometry3d T_cw = CameraFromWorld(poses[observer]);
  const int w = camera_.width, h = camera_.height;
  // A vertex is hidden when something is this much nearer at its pixel
  // (more than the drone's own depth, so self-occlusion does not count).
  const double hide_m = 0.25 + opts_.drone.width_m;
  for (size_t j = 0; j < poses.size(); ++j) {
    if (j == observer) continue;
    const Eigen::Vector3d c = T_cw * poses[j].p;
    if (c.z() <= opts_.near_m + opts_.drone.width_m) continue;
    const Eigen::Matrix3d R = poses[j].q.normalized().toRotationMatrix();
    double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
    int inside = 0, seen = 0;
    for (size_t i = 0; i < drone_.vertices(); ++i) {
      const Eigen::Vector3d x(drone_.xyz[3 * i], drone_.xyz[3 * i + 1], drone_.xyz[3 * i + 2]);
      const Eigen::Vector3d p = T_cw * (poses[j].p + R * x);
      const double u = camera_.fx * p.x() / p.z() + camera_.cx;
      const double v = camera_.fy * p.y() / p.z() + camera_.cy;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
      const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
      if (iu < 0 || iv < 0 || iu >= w || iv >= h) continue;
      ++inside;
      seen += metric_.at<float>(iv, iu) > p.z() - hide_m;
    }
    if (inside == 0) continue;
    TrueBox b;
    b.drone = j;
    b.unclipped_area_px = (u1 - u0) * (v1 - v0);
    const double cu0 = std::max(-0.5, u0), cv0 = std::max(-0.5, v0);
    const double cu1 = std::min(w - 0.5, u1), cv1 = std::min(h - 0.5, v1);
    b.box = cv::Rect2d(cu0, cv0, std::max(0.0, cu1 - cu0), std::max(0.0, cv1 - cv0));
    b.distance_m = c.norm();
    b.p_camera = c;
    b.visible_fraction = static_cast<double>(seen) / drone_.vertices();
    out->boxes.push_back(b);
  }
}

}  // namespace swarmfuse::render
