#include "render/mesh.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace swarmfuse::render {
namespace {

void Push(std::vector<float>* v, const Eigen::Vector3f& x) {
  v->insert(v->end(), {x.x(), x.y(), x.z()});
}

// One quad a-b-c-d (counter-clockwise seen from outside) as two triangles.
void AddQuad(const Eigen::Vector3f (&p)[4], const Eigen::Vector3f& n, const Eigen::Vector3f& rgb,
             const float (*uv)[2], Mesh* mesh) {
  static constexpr int kOrder[6] = {0, 1, 2, 0, 2, 3};
  for (int k : kOrder) {
    Push(&mesh->xyz, p[k]);
    Push(&mesh->normal, n);
    Push(&mesh->rgb, rgb);
    if (uv) mesh->uv.insert(mesh->uv.end(), {uv[k][0], uv[k][1]});
  }
}

// The 8 corners of a box, transformed by `f`, drawn as 6 quads.
template <typename F>
void AddBoxWith(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, const Eigen::Vector3f& rgb,
                float uv_per_m, const F& f, const Eigen::Matrix3f& R, Mesh* mesh) {
  auto corner = [&](int i) -> Eigen::Vector3f {
    return f(
        Eigen::Vector3f(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z()));
  };
  // Faces as corner indices (outward counter-clockwise) and their normal.
  static constexpr int kFaces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                                       {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  static const Eigen::Vector3f kNormals[6] = {-Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitX(),
                                              -Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitY(),
                                              -Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitZ()};
  const Eigen::Vector3f size = hi - lo;
  for (int f6 = 0; f6 < 6; ++f6) {
    Eigen::Vector3f p[4];
    for (int k = 0; k < 4; ++k) p[k] = corner(kFaces[f6][k]);
    if (uv_per_m > 0.0f) {
      const int a = f6 / 2 == 0 ? 1 : 0, b = f6 / 2 == 2 ? 1 : 2;
      const float su = size[a] * uv_per_m, sv = size[b] * uv_per_m;
      const float uv[4][2] = {{0, 0}, {su, 0}, {su, sv}, {0, sv}};
      AddQuad(p, R * kNormals[f6], rgb, uv, mesh);
    } else {
      AddQuad(p, R * kNormals[f6], rgb, nullptr, mesh);
    }
  }
}

// A procedural texture: a base colour, blotches, stripes and posters, with
// fine noise, so walls and floor are neither flat nor periodic in one cell.
std::vector<uint8_t> MakeTexture(int size, cv::RNG& rng, bool tiles) {
  cv::Mat img(size, size, CV_8UC3);
  const cv::Scalar base(rng.uniform(60, 220), rng.uniform(60, 220), rng.uniform(60, 220));
  img.setTo(base);
  if (tiles) {
    const int step = size / 4;
    for (int i = 0; i <= size; i += step) {
      cv::line(img, {i, 0}, {i, size}, base * 0.6, 2);
      cv::line(img, {0, i}, {size, i}, base * 0.6, 2);
    }
  }
  for (int k = 0; k < 25; ++k) {
    const cv::Point c(rng.uniform(0, size), rng.uniform(0, size));
    const cv::Scalar col(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255));
    if (k % 3 == 0) {
      cv::rectangle(img, c, c + cv::Point(rng.uniform(8, 60), rng.uniform(8, 60)), col, cv::FILLED);
    } else if (k % 3 == 1) {
      cv::circle(img, c, rng.uniform(4, 30), col, cv::FILLED);
    } else {
      cv::line(img, c, {rng.uniform(0, size), rng.uniform(0, size)}, col, rng.uniform(1, 5));
    }
  }
  cv::Mat noise(size, size, CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(12));
  cv::Mat out;
  cv::add(img, noise, out, cv::noArray(), CV_8UC3);
  cv::cvtColor(out, out, cv::COLOR_BGR2RGB);
  return std::vector<uint8_t>(out.data, out.data + out.total() * 3);
}

Eigen::Vector3f Grey(float g) { return Eigen::Vector3f(g, g, g); }

// Drone-like clutter: the quadrotor's colours in other shapes, or its parts.
void AddDroneLike(const Eigen::Vector3f& c, float yaw, int kind, const Eigen::Vector3f& shelf_rgb,
                  Mesh* mesh) {
  const Eigen::Vector3f dark = Grey(0.16f), light(0.72f, 0.74f, 0.78f);
  const float z = c.z();
  switch (kind) {
    case 0:  // a dark cross, bigger than a drone, with no rotors
      AddYawedBox(c, {0.7f, 0.04f, 0.04f}, yaw, dark, mesh);
      AddYawedBox(c, {0.7f, 0.04f, 0.04f}, yaw + 1.57f, dark, mesh);
      break;
    case 1:  // a stack of rotor-like discs on a dark post
      for (int i = 0; i < 3; ++i)
        AddDisc(c + Eigen::Vector3f(0, 0, 0.08f * i), 0.06f, 0.02f, 10, light, mesh);
      AddYawedBox({c.x(), c.y(), 0.5f * z}, {0.04f, 0.04f, z}, 0.0f, dark, mesh);
      break;
    case 2:  // a dark box the size of the drone's body on a shelf
      AddYawedBox(c, {0.3f, 0.2f, 0.08f}, yaw, dark, mesh);
      AddYawedBox(c - Eigen::Vector3f(0, 0, 0.06f), {0.6f, 0.4f, 0.03f}, yaw, shelf_rgb, mesh);
      break;
    default:  // two discs on a bar: half a drone
      AddYawedBox(c, {0.3f, 0.03f, 0.03f}, yaw, dark, mesh);
      for (float s : {-1.0f, 1.0f})
        AddDisc(c + Eigen::Vector3f(s * 0.15f * std::cos(yaw), s * 0.15f * std::sin(yaw), 0.02f),
                0.05f, 0.02f, 10, light, mesh);
  }
}

}  // namespace

void AddBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, const Eigen::Vector3f& rgb,
            Mesh* mesh, float uv_per_m) {
  AddBoxWith(
      lo, hi, rgb, uv_per_m, [](const Eigen::Vector3f& x) -> Eigen::Vector3f { return x; },
      Eigen::Matrix3f::Identity(), mesh);
}

void AddYawedBox(const Eigen::Vector3f& c, const Eigen::Vector3f& size, float yaw,
                 const Eigen::Vector3f& rgb, Mesh* mesh) {
  const Eigen::Matrix3f R = Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  AddBoxWith(
      -0.5f * size, 0.5f * size, rgb, 0.0f,
      [&](const Eigen::Vector3f& x) -> Eigen::Vector3f { return c + R * x; }, R, mesh);
}

void AddDisc(const Eigen::Vector3f& c, float radius, float thickness, int sides,
             const Eigen::Vector3f& rgb, Mesh* mesh) {
  const Eigen::Vector3f up(0, 0, 0.5f * thickness);
  for (int i = 0; i < sides; ++i) {
    const float a0 = 2.0f * M_PI * i / sides, a1 = 2.0f * M_PI * (i + 1) / sides;
    const Eigen::Vector3f r0(radius * std::cos(a0), radius * std::sin(a0), 0);
    const Eigen::Vector3f r1(radius * std::cos(a1), radius * std::sin(a1), 0);
    const Eigen::Vector3f side[4] = {c + r0 - up, c + r1 - up, c + r1 + up, c + r0 + up};
    AddQuad(side, (r0 + r1).normalized(), rgb, nullptr, mesh);
    for (float s : {1.0f, -1.0f}) {  // top and bottom triangles
      const Eigen::Vector3f n(0, 0, s);
      const Eigen::Vector3f tri[3] = {c + s * up, c + s * up + (s > 0 ? r0 : r1),
                                      c + s * up + (s > 0 ? r1 : r0)};
      for (const auto& p : tri) {
        Push(&mesh->xyz, p);
        Push(&mesh->normal, n);
        Push(&mesh->rgb, rgb);
      }
    }
  }
}

Mesh MakeQuadrotor(const QuadrotorShape& shape) {
  Mesh m;
  const float half = 0.5f * shape.width_m;
  const float rotor_r = 0.3f * half;
  const float a = half - rotor_r;  // rotor centres at (±a, ±a)
  const float height = static_cast<float>(shape.height_m);
  const float top = 0.3f * height, bottom = top - height;
  const Eigen::Vector3f body_rgb = Grey(0.16f), rotor_rgb(0.72f, 0.74f, 0.78f);
  const Eigen::Vector3f accent(0.85f, 0.25f, 0.1f);
  AddBox({-0.3f * half, -0.3f * half, -0.5f * top}, {0.3f * half, 0.3f * half, 0.5f * top},
         body_rgb, &m);
  AddBox({0.3f * half, -0.1f * half, -0.2f * top}, {0.38f * half, 0.1f * half, 0.2f * top}, accent,
         &m);
  const float arm_len = std::sqrt(2.0f) * a, arm_w = 0.09f * half;
  for (int k = 0; k < 4; ++k) {
    const float sx = k & 1 ? 1.0f : -1.0f, sy = k & 2 ? 1.0f : -1.0f;
    const float yaw = std::atan2(sy, sx);
    AddYawedBox({0.5f * sx * a, 0.5f * sy * a, 0.0f}, {arm_len, arm_w, arm_w}, yaw, body_rgb, &m);
    AddDisc({sx * a, sy * a, top - 0.1f * height}, rotor_r, 0.2f * height, 10, rotor_rgb, &m);
    // Legs under the arms, down to the bottom of the drone.
    const Eigen::Vector3f leg(0.6f * sx * a, 0.6f * sy * a, 0.5f * (bottom - 0.5f * top));
    AddYawedBox(leg, {arm_w, arm_w, -bottom - 0.5f * top}, 0.0f, body_rgb, &m);
  }
  return m;
}

Room MakeRoom(const Eigen::Vector3d& fly_lo, const Eigen::Vector3d& fly_hi, const RoomOptions& opts,
              uint64_t seed) {
  cv::RNG rng(seed ^ 0x9e3779b97f4a7c15ULL);
  Room room;
  const float m = opts.margin_m;
  Eigen::Vector3f lo(fly_lo.x() - m, fly_lo.y() - m, 0.0f);
  Eigen::Vector3f hi(fly_hi.x() + m, fly_hi.y() + m,
                     std::max<float>(opts.height_m, fly_hi.z() + 1.0f));
  for (int a = 0; a < 2; ++a) {  // at least min_size_m wide
    const float grow = 0.5f * std::max(0.0f, float(opts.min_size_m) - (hi[a] - lo[a]));
    lo[a] -= grow;
    hi[a] += grow;
  }
  room.lo = lo;
  room.hi = hi;
  room.texture_size_px = opts.texture_size_px;
  room.wall_texture = MakeTexture(opts.texture_size_px, rng, false);
  room.floor_texture = MakeTexture(opts.texture_size_px, rng, true);
  // The room is a box seen from inside: its normals point inwards, which a
  // box's outward faces with flipped normals give (lighting only).
  const float kUv = 0.35f;  // one texture repeat every ~3 m
  Mesh walls;
  AddBox(lo, hi, Grey(1.0f), &walls, kUv);
  for (size_t i = 0; i < walls.normal.size(); ++i) walls.normal[i] = -walls.normal[i];
  // AddBox emits faces -x, +x, -y, +y (walls) then -z, +z (floor, ceiling).
  room.wall_vertices = 4 * 6;
  room.surfaces = std::move(walls);
  const Eigen::Vector3f flo = fly_lo.cast<float>(), fhi = fly_hi.cast<float>();
  auto in_flight = [&](float x, float y, float r) {
    return x + r > flo.x() - 0.8f && x - r < fhi.x() + 0.8f && y + r > flo.y() - 0.8f &&
           y - r < fhi.y() + 0.8f;
  };
  // A random position in the band between the flight volume and the walls.
  auto place = [&](float r, Eigen::Vector2f* xy) {
    for (int tries = 0; tries < 50; ++tries) {
      const float x = rng.uniform(lo.x() + r, hi.x() - r), y = rng.uniform(lo.y() + r, hi.y() - r);
      if (!in_flight(x, y, r)) {
        *xy = {x, y};
        return true;
      }
    }
    return false;
  };
  auto colour = [&]() {
    return Eigen::Vector3f(rng.uniform(0.05f, 0.95f), rng.uniform(0.05f, 0.95f),
                           rng.uniform(0.05f, 0.95f));
  };
  Eigen::Vector2f xy;
  for (int k = 0; k < opts.clutter_count; ++k) {
    const Eigen::Vector3f size(rng.uniform(0.2f, 1.2f), rng.uniform(0.2f, 1.2f),
                               k % 4 == 0 ? hi.z() : rng.uniform(0.2f, 2.0f));
    if (!place(0.5f * size.head<2>().norm(), &xy)) continue;
    AddYawedBox({xy.x(), xy.y(), 0.5f * size.z()}, size, rng.uniform(0.0f, 3.14f), colour(),
                &room.clutter);
  }
  for (int k = 0; k < opts.drone_like_count; ++k) {
    if (!place(0.4f, &xy)) continue;
    const float z = rng.uniform(0.3f, 2.2f), yaw = rng.uniform(0.0f, 3.14f);
    const Eigen::Vector3f c(xy.x(), xy.y(), z);
    AddDroneLike(c, yaw, k % 4, colour(), &room.clutter);
  }
  return room;
}

}  // namespace swarmfuse::render
