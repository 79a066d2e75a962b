#include "sim/formation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "core/enum_names.h"

namespace swarmfuse::sim {
namespace {

constexpr EnumName<FormationShape> kShapes[] = {
    {FormationShape::kLine, "line"},     {FormationShape::kColumn, "column"},
    {FormationShape::kV, "v"},           {FormationShape::kTriangle, "triangle"},
    {FormationShape::kSquare, "square"}, {FormationShape::kPentagon, "pentagon"},
    {FormationShape::kCircle, "circle"},
};

[[noreturn]] void Fail(FormationShape shape, int n, const std::string& why) {
  throw std::invalid_argument("formation '" + FormationShapeName(shape) + "' with " +
                              std::to_string(n) + " drones: " + why);
}

double TotalSquared(const std::vector<Eigen::Vector3d>& from,
                    const std::vector<Eigen::Vector3d>& slots, const std::vector<int>& perm) {
  double s = 0.0;
  for (size_t i = 0; i < from.size(); ++i) s += (slots[perm[i]] - from[i]).squaredNorm();
  return s;
}

}  // namespace

std::optional<FormationShape> ParseFormationShape(const std::string& name) {
  return EnumFromName(kShapes, name);
}

std::string FormationShapeName(FormationShape shape) { return EnumToName(kShapes, shape); }

const std::vector<std::string>& FormationShapeNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& s : kShapes) v.push_back(s.name);
    return v;
  }();
  return names;
}

std::vector<Eigen::Vector2d> FormationSlots(FormationShape shape, int n, double spacing) {
  if (n < 1) Fail(shape, n, "need at least one drone");
  if (!(spacing > 0.0)) Fail(shape, n, "spacing must be > 0");
  const double s = spacing;
  std::vector<Eigen::Vector2d> p;
  switch (shape) {
    case FormationShape::kLine:
      for (int i = 0; i < n; ++i) p.emplace_back(0.0, (i - 0.5 * (n - 1)) * s);
      break;
    case FormationShape::kColumn:
      for (int i = 0; i < n; ++i) p.emplace_back(-(i - 0.5 * (n - 1)) * s, 0.0);
      break;
    case FormationShape::kV: {
      const double half = 35.0 * M_PI / 180.0;
      p.emplace_back(0.0, 0.0);
      for (int k = 1; k < n; ++k) {
        const int arm = (k + 1) / 2;
        const double side = (k % 2 == 1) ? 1.0 : -1.0;
        p.emplace_back(-arm * s * std::cos(half), side * arm * s * std::sin(half));
      }
      break;
    }
    case FormationShape::kTriangle:
      // Rows of 1, 2, 3, … on a triangular lattice. A partial last row takes
      // lattice sites symmetric about the axis where it can, so every
      // nearest neighbour stays `spacing` away.
      for (int row = 0, placed = 0; placed < n; ++row) {
        const int sites = row + 1, m = std::min(sites, n - placed);
        std::vector<int> cols;
        if ((sites - m) % 2 == 0) {
          for (int c = (sites - m) / 2; c < (sites + m) / 2; ++c) cols.push_back(c);
        } else if (m % 2 == 0 || row % 2 == 0) {
          if (m % 2 == 1) cols.push_back(row / 2);  // the centre site
          for (int k = 0; k < m / 2; ++k) {
            cols.push_back(k);
            cols.push_back(row - k);
          }
        } else {
          for (int c = 0; c < m; ++c) cols.push_back(c);
        }
        for (int c : cols) p.emplace_back(-row * s * std::sqrt(3.0) / 2.0, (c - 0.5 * row) * s);
        placed += m;
      }
      break;
    case FormationShape::kSquare: {
      if (n < 4 || n > 9) Fail(shape, n, "needs 4 to 9 drones");
      const double L = n == 4 ? s : (n == 5 ? s * std::sqrt(2.0) : 2.0 * s);
      const double h = L / 2;
      const Eigen::Vector2d all[9] = {{h, h},   {h, -h},   {-h, -h},  {-h, h}, {0, 0},
                                      {h, 0.0}, {0.0, -h}, {-h, 0.0}, {0.0, h}};
      for (int i = 0; i < n; ++i) p.push_back(all[i]);
      break;
    }
    case FormationShape::kPentagon:
      if (n != 5) Fail(shape, n, "needs exactly 5 drones (use 'circle')");
      [[fallthrough]];
    case FormationShape::kCircle: {
      if (n < 2) Fail(shape, n, "needs at least 2 drones");
      const double r = s / (2.0 * std::sin(M_PI / n));
      for (int k = 0; k < n; ++k) {
        const double a = 2.0 * M_PI * k / n;
        p.emplace_back(r * std::cos(a), r * std::sin(a));
      }
      break;
    }
  }
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& q : p) c += q;
  c /= static_cast<double>(p.size());
  for (auto& q : p) q -= c;
  return p;
}

double MinSeparationLinear(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                           const Eigen::Vector3d& b0, const Eigen::Vector3d& b1) {
  const Eigen::Vector3d d0 = a0 - b0;
  const Eigen::Vector3d e = (a1 - b1) - d0;
  const double ee = e.squaredNorm();
  const double s = ee > 1e-18 ? std::clamp(-d0.dot(e) / ee, 0.0, 1.0) : 0.0;
  return (d0 + s * e).norm();
}

double MinSeparationTransition(const std::vector<Eigen::Vector3d>& from,
                               const std::vector<Eigen::Vector3d>& to) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < from.size(); ++i) {
    for (size_t j = i + 1; j < from.size(); ++j) {
      best = std::min(best, MinSeparationLinear(from[i], to[i], from[j], to[j]));
    }
  }
  return best;
}

std::vector<int> AssignSlots(const std::vector<Eigen::Vector3d>& from,
                             const std::vector<Eigen::Vector3d>& slots) {
  if (from.size() != slots.size()) {
    throw std::invalid_argument("AssignSlots: as many slots as drones are required");
  }
  const int n = static_cast<int>(from.size());
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  if (n <= 1) return perm;
  if (n <= 8) {
    std::vector<int> best = perm;
    double best_sep = -1.0, best_sq = 0.0;
    std::vector<Eigen::Vector3d> to(n);
    do {
      for (int i = 0; i < n; ++i) to[i] = slots[perm[i]];
      const double sep = MinSeparationTransition(from, to);
      const double sq = TotalSquared(from, slots, perm);
      if (sep > best_sep + 1e-9 || (std::abs(sep - best_sep) <= 1e-9 && sq < best_sq - 1e-9)) {
        best = perm;
        best_sep = sep;
        best_sq = sq;
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
    return best;
  }
  // Pairwise swaps until the total squared distance stops improving.
  for (bool improved = true; improved;) {
    improved = false;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const double before =
            (slots[perm[i]] - from[i]).squaredNorm() + (slots[perm[j]] - from[j]).squaredNorm();
        const double after =
            (slots[perm[j]] - from[i]).squaredNorm() + (slots[perm[i]] - from[j]).squaredNorm();
        if (after < before - 1e-12) {
          std::swap(perm[i], perm[j]);
          improved = true;
        }
      }
    }
  }
  return perm;
}

}  // namespace swarmfuse::sim
