// Triangle meshes of the rendered world: the one quadrotor model every drone
// is drawn with, and a textured room with clutter. Plain vertex arrays, so the
// renderer draws each with a single glDrawArrays call.
#ifndef SWARMFUSE_RENDER_MESH_H_
#define SWARMFUSE_RENDER_MESH_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace swarmfuse::render {

struct Mesh {
  std::vector<float> xyz;     // 3 per vertex
  std::vector<float> normal;  // 3 per vertex
  std::vector<float> rgb;     // 3 per vertex, in [0, 1]
  std::vector<float> uv;      // 2 per vertex (textured meshes only)
  size_t vertices() const { return xyz.size() / 3; }
};

// An axis-aligned box [lo, hi], 12 triangles; uv_per_m > 0 adds texture
// coordinates (the texture repeats every 1 / uv_per_m metres).
void AddBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, const Eigen::Vector3f& rgb,
            Mesh* mesh, float uv_per_m = 0.0f);
// A box of size `size` centred at `c`, rotated by `yaw` about z.
void AddYawedBox(const Eigen::Vector3f& c, const Eigen::Vector3f& size, float yaw,
                 const Eigen::Vector3f& rgb, Mesh* mesh);
// A closed n-gon prism (a rotor disc), axis along z.
void AddDisc(const Eigen::Vector3f& c, float radius, float thickness, int sides,
             const Eigen::Vector3f& rgb, Mesh* mesh);

// The quadrotor in its body frame (x forward, z up): body, four arms on the
// diagonals, four rotor discs, four legs. Its extent is width_m across the
// rotors (along x or y) and height_m from the leg tips to the rotor tops.
struct QuadrotorShape {
  double width_m = 0.35;
  double height_m = 0.15;
};
Mesh MakeQuadrotor(const QuadrotorShape& shape);

// The room: floor, walls and ceiling inside [lo, hi] (textured), and clutter
// (untextured) that keeps clear of the flight volume [fly_lo, fly_hi]. Part
// of the clutter is drone-like (the drone's colours, crosses and discs) so a
// detector trained on these images learns those as negatives.
struct RoomOptions {
  double margin_m = 2.5;      // walls this far outside the flight volume
  double min_size_m = 6.0;    // the room is at least this wide and long
  double height_m = 3.2;      // ceiling height above the floor (z = 0)
  int clutter_count = 28;     // boxes, pillars and shelves by the walls
  int drone_like_count = 10;  // crosses, disc stacks, dark boxes
  int texture_size_px = 256;  // square wall and floor textures
};
struct Room {
  Mesh surfaces;  // textured: walls (texture 0) then floor and ceiling (texture 1)
  size_t wall_vertices = 0;
  Mesh clutter;
  std::vector<uint8_t> wall_texture;   // RGB, texture_size_px²
  std::vector<uint8_t> floor_texture;  // RGB
  int texture_size_px = 0;
  Eigen::Vector3f lo, hi;
};
Room MakeRoom(const Eigen::Vector3d& fly_lo, const Eigen::Vector3d& fly_hi, const RoomOptions& opts,
              uint64_t seed);

}  // namespace swarmfuse::render

#endif  // SWARMFUSE_RENDER_MESH_H_
