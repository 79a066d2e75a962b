#include "sim/scenario.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <system_error>

#include "core/pose4.h"

namespace swarmfuse::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

YawSpec FaceDrone(DroneId id) {
  YawSpec y;
  y.mode = YawMode::kFaceDrone;
  y.drone = id;
  return y;
}

Waypoint Pass(double x, double y, double z) { return {Eigen::Vector3d(x, y, z), 0.0, 0.0}; }
Waypoint Stop(double x, double y, double z, double hover_s) {
  return {Eigen::Vector3d(x, y, z), hover_s, 0.0};
}

// Drone 1 flies fast loops around drone 0, which drifts about slowly; each
// faces the other so both cameras see the other drone most of the time.
Scenario TwoDroneAggressive() {
  Scenario s;
  s.name = "two_drone_aggressive";
  s.limits = {2.0, 3.0};
  DronePlan d0;
  d0.id = 0;
  d0.start = {0.0, 0.0, 1.3};
  d0.start_hover_s = 4.0;
  d0.yaw = FaceDrone(1);
  d0.limits = TrajectoryLimits{0.4, 0.5};
  d0.waypoints = {Pass(0.5, 0.4, 1.5), Stop(0.3, -0.5, 1.2, 6.0), Pass(-0.4, -0.2, 1.4),
                  Stop(-0.5, 0.4, 1.6, 6.0), Stop(0.0, 0.0, 1.3, 4.0)};
  DronePlan d1;
  d1.id = 1;
  d1.start = {3.0, 0.0, 1.5};
  d1.start_hover_s = 4.0;
  d1.yaw = FaceDrone(0);
  d1.waypoints = {Pass(1.35, 2.35, 1.0),   Pass(-1.35, 2.35, 1.9),    Stop(-2.7, 0.0, 1.2, 5.0),
                  Pass(-1.35, -2.35, 1.8), Pass(1.35, -2.35, 1.0),    Stop(2.7, 0.0, 2.0, 5.0),
                  Pass(1.35, 2.35, 1.4),   Stop(-2.3, 1.4, 1.0, 5.0), Pass(-0.9, -2.7, 1.8),
                  Stop(2.7, 0.0, 1.5, 4.0)};
  s.drones = {d0, d1};
  return s;
}

// Three drones rotate their triangle vertex to vertex with hovers, bulging out
// and climbing between vertices, facing the others' centroid.
Scenario ThreeDrone() {
  Scenario s;
  s.name = "three_drone";
  s.limits = {1.0, 1.0};
  const double r = 2.2;
  auto vertex = [&](int k) {
    const double a = (90.0 + 120.0 * k) * kDeg;
    return Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
  };
  const double z[3] = {1.2, 1.5, 1.8};
  for (int i = 0; i < 3; ++i) {
    DronePlan d;
    d.id = i;
    const Eigen::Vector2d v0 = vertex(i);
    d.start = {v0.x(), v0.y(), z[i]};
    d.start_hover_s = 4.0;
    for (int m = 1; m <= 4; ++m) {
      const Eigen::Vector2d a = vertex(i + m - 1), b = vertex(i + m);
      const Eigen::Vector2d mid = 0.5 * (a + b);
      const Eigen::Vector2d out = mid.normalized() * (mid.norm() + 0.5);
      d.waypoints.push_back(Pass(out.x(), out.y(), z[i] + 0.4));
      d.waypoints.push_back(Stop(b.x(), b.y(), z[(i + m) % 3], 4.0));
    }
    s.drones.push_back(d);
  }
  return s;
}

// Five drones switch among formations, hovering between switches, and
// translate as a whole.
Scenario FiveDroneFormation() {
  Scenario s;
  s.name = "five_drone_formation";
  s.limits = {1.0, 1.0};
  FormationPlan f;
  f.drones = {0, 1, 2, 3, 4};
  f.spacing_m = 2.0;
  f.altitude_m = 1.5;
  f.hover_s = 7.0;
  auto step = [](FormationShape shape, double cx, double cy, double heading_deg) {
    FormationStep st;
    st.shape = shape;
    st.center = {cx, cy};
    st.heading_deg = heading_deg;
    return st;
  };
  f.steps = {step(FormationShape::kPentagon, 0, 0, 0), step(FormationShape::kLine, 0, 0, 0),
             step(FormationShape::kV, 0, 0, 0),        step(FormationShape::kV, 4, 0, 0),
             step(FormationShape::kSquare, 4, 0, 0),   step(FormationShape::kColumn, 4, 0, 90),
             step(FormationShape::kCircle, 0, 2, 36),  step(FormationShape::kTriangle, 0, 2, 180),
             step(FormationShape::kLine, -2, 0, 90),   step(FormationShape::kPentagon, 0, 0, 0)};
  f.steps.front().hover_s = 8.0;
  f.steps.back().hover_s = 8.0;
  s.formation = f;
  return s;
}

// five_drone_formation with one drone moving at a time: the other four hover
// through every switch, as in flights where drones take turns.
Scenario FiveDroneSequential() {
  Scenario s = FiveDroneFormation();
  s.name = "five_drone_sequential";
  s.formation->switching = FormationPlan::Switching::kSequential;
  return s;
}

[[noreturn]] void PlanError(const Scenario& s, const std::string& what) {
  throw ScenarioError("scenario '" + s.name + "': " + what);
}

Eigen::Vector3d SlotWorld(const FormationStep& st, const FormationPlan& f,
                          const Eigen::Vector2d& slot, size_t k) {
  const Eigen::Vector2d xy = st.center + Eigen::Rotation2Dd(st.heading_deg * kDeg) * slot;
  const double z = st.altitude_m.value_or(f.altitude_m) + (k % 2 == 1 ? f.stagger_m : 0.0);
  return {xy.x(), xy.y(), z};
}

std::vector<DroneFlight> PlanWaypoints(const Scenario& s) {
  std::vector<DroneFlight> out;
  for (const DronePlan& d : s.drones) {
    const TrajectoryLimits limits = d.limits.value_or(s.limits);
    DroneFlight f;
    f.id = d.id;
    f.position = PiecewisePolynomial::Hover(d.start, d.start_hover_s);
    std::vector<Eigen::Vector3d> leg = {d.start};
    for (size_t i = 0; i < d.waypoints.size(); ++i) {
      const Waypoint& w = d.waypoints[i];
      if ((w.p - leg.back()).norm() < 1e-6) {
        PlanError(s, "drone " + std::to_string(d.id) + ": waypoint " + std::to_string(i) +
                         " repeats the previous point");
      }
      leg.push_back(w.p);
      if (w.hover_s > 0.0 || i + 1 == d.waypoints.size()) {
        try {
          f.position.Append(PlanMinSnap(leg, limits, w.min_time_s));
        } catch (const std::invalid_argument& e) {
          PlanError(s, "drone " + std::to_string(d.id) + ": " + e.what());
        }
        f.position.AppendHover(w.hover_s);
        leg = {w.p};
      }
    }
    f.yaw_schedule = {{0.0, d.yaw}};
    out.push_back(std::move(f));
  }
  return out;
}

[[noreturn]] void StepError(const Scenario& s, size_t k, const std::string& what) {
  PlanError(s, "formation step " + std::to_string(k) + " (" +
                   FormationShapeName(s.formation->steps[k].shape) + "): " + what);
}

// Legs in lockstep: every drone's leg is the same normalized polynomial
// scaled by its displacement, so the separation check is exact.
void PlanLockstepSwitch(const Scenario& s, size_t k, const std::vector<Eigen::Vector3d>& pos,
                        const std::vector<Eigen::Vector3d>& to, std::vector<DroneFlight>* out) {
  const FormationStep& st = s.formation->steps[k];
  const double sep = MinSeparationTransition(pos, to);
  if (s.min_separation_m > 0.0 && sep < s.min_separation_m) {
    StepError(s, k,
              "drones come within " + std::to_string(sep) +
                  " m during the switch (min_separation_m " + std::to_string(s.min_separation_m) +
                  ")");
  }
  const size_t n = pos.size();
  std::vector<PiecewisePolynomial> legs(n);
  double move = st.min_time_s;
  for (size_t i = 0; i < n; ++i) {
    if ((to[i] - pos[i]).norm() < 1e-6) continue;
    legs[i] = PlanMinSnap({pos[i], to[i]}, s.limits);
    move = std::max(move, legs[i].duration());
  }
  if (move <= 0.0) return;
  for (size_t i = 0; i < n; ++i) {
    if (legs[i].empty()) {
      (*out)[i].position.AppendHover(move);
    } else {
      legs[i].ScaleTime(move / legs[i].duration());
      (*out)[i].position.Append(legs[i]);
    }
  }
}

double PointSegmentDistance(const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - q).norm();
}

// One drone at a time, in a straight rest-to-rest leg (a two-point min-snap
// path is the segment), while the others hover where they are; the next to
// fly is the one whose path keeps farthest from the others.
// st.min_time_s bounds the whole switch from below.
void PlanSequentialSwitch(const Scenario& s, size_t k, const std::vector<Eigen::Vector3d>& pos,
                          const std::vector<Eigen::Vector3d>& to, std::vector<DroneFlight>* out) {
  const FormationStep& st = s.formation->steps[k];
  const size_t n = pos.size();
  std::vector<Eigen::Vector3d> at = pos;
  std::vector<bool> pending(n);
  for (size_t i = 0; i < n; ++i) pending[i] = (to[i] - pos[i]).norm() >= 1e-6;
  double elapsed = 0.0;
  while (true) {
    // The pending drone whose path keeps farthest from the hovering ones.
    std::optional<size_t> next;
    double best_sep = -1.0;
    for (size_t i = 0; i < n; ++i) {
      if (!pending[i]) continue;
      double sep = std::numeric_limits<double>::infinity();
      for (size_t j = 0; j < n; ++j) {
        if (j != i) sep = std::min(sep, PointSegmentDistance(at[j], at[i], to[i]));
      }
      if (sep > best_sep) {
        best_sep = sep;
        next = i;
      }
    }
    if (!next) break;
    if (s.min_separation_m > 0.0 && best_sep < s.min_separation_m) {
      StepError(s, k,
                "no drone can fly next without passing within " + std::to_string(best_sep) +
                    " m of a hovering one (min_separation_m " + std::to_string(s.min_separation_m) +
                    ")");
    }
    const PiecewisePolynomial leg = PlanMinSnap({at[*next], to[*next]}, s.limits);
    for (size_t i = 0; i < n; ++i) {
      if (i == *next) {
        (*out)[i].position.Append(leg);
      } else {
        (*out)[i].position.AppendHover(leg.duration());
      }
    }
    elapsed += leg.duration();
    at[*next] = to[*next];
    pending[*next] = false;
  }
  if (st.min_time_s > elapsed) {
    for (auto& d : *out) d.position.AppendHover(st.min_time_s - elapsed);
  }
}

std::vector<DroneFlight> PlanFormation(const Scenario& s) {
  const FormationPlan& f = *s.formation;
  const size_t n = f.drones.size();
  if (n == 0) PlanError(s, "formation has no drones");
  if (f.steps.empty()) PlanError(s, "formation has no steps");
  auto slots_of = [&](size_t k) {
    const FormationStep& st = f.steps[k];
    std::vector<Eigen::Vector2d> local;
    try {
      local = FormationSlots(st.shape, static_cast<int>(n), st.spacing_m.value_or(f.spacing_m));
    } catch (const std::invalid_argument& e) {
      PlanError(s, "formation step " + std::to_string(k) + ": " + e.what());
    }
    std::vector<Eigen::Vector3d> world;
    for (size_t i = 0; i < n; ++i) world.push_back(SlotWorld(st, f, local[i], i));
    return world;
  };
  std::vector<Eigen::Vector3d> pos = slots_of(0);
  std::vector<DroneFlight> out(n);
  const double hover0 = f.steps[0].hover_s.value_or(f.hover_s);
  for (size_t i = 0; i < n; ++i) {
    out[i].id = f.drones[i];
    out[i].position = PiecewisePolynomial::Hover(pos[i], hover0);
    out[i].yaw_schedule = {{0.0, f.steps[0].yaw.value_or(f.yaw)}};
  }
  for (size_t k = 1; k < f.steps.size(); ++k) {
    const FormationStep& st = f.steps[k];
    const std::vector<Eigen::Vector3d> slots = slots_of(k);
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    if (f.auto_assign) perm = AssignSlots(pos, slots);
    std::vector<Eigen::Vector3d> to(n);
    for (size_t i = 0; i < n; ++i) to[i] = slots[perm[i]];
    const double t_start = out[0].position.duration();
    const double hover = st.hover_s.value_or(f.hover_s);
    if (f.switching == FormationPlan::Switching::kSequential) {
      PlanSequentialSwitch(s, k, pos, to, &out);
    } else {
      PlanLockstepSwitch(s, k, pos, to, &out);
    }
    for (size_t i = 0; i < n; ++i) {
      out[i].position.AppendHover(hover);
      out[i].yaw_schedule.push_back({t_start, st.yaw.value_or(f.yaw)});
    }
    pos = to;
  }
  return out;
}

}  // namespace

const std::vector<std::string>& BuiltinScenarioNames() {
  static const std::vector<std::string> names = {"two_drone_aggressive", "three_drone",
                                                 "five_drone_formation", "five_drone_sequential"};
  return names;
}

Scenario BuiltinScenario(const std::string& name) {
  if (name == "two_drone_aggressive") return TwoDroneAggressive();
  if (name == "three_drone") return ThreeDrone();
  if (name == "five_drone_formation") return FiveDroneFormation();
  if (name == "five_drone_sequential") return FiveDroneSequential();
  std::string known;
  for (const std::string& n : BuiltinScenarioNames()) known += (known.empty() ? "" : ", ") + n;
  throw ScenarioError("unknown built-in scenario '" + name + "' (built-ins: " + known + ")");
}

Scenario LoadScenario(const std::string& name_or_yaml_path) {
  const auto& names = BuiltinScenarioNames();
  if (std::find(names.begin(), names.end(), name_or_yaml_path) != names.end()) {
    return BuiltinScenario(name_or_yaml_path);
  }
  const std::filesystem::path path(name_or_yaml_path);
  std::error_code ec;  // a name too long for a path is not an existing file
  if (std::filesystem::exists(path, ec)) return LoadScenarioFile(path);
  std::string known;
  for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
  throw ScenarioError("'" + name_or_yaml_path +
                      "' is neither a built-in scenario nor an existing file (built-ins: " + known +
                      ")");
}

Flight PlanFlight(const Scenario& s) {
  if (s.formation && !s.drones.empty()) {
    PlanError(s, "give either a formation or per-drone waypoints, not both");
  }
  if (!s.formation && s.drones.empty()) PlanError(s, "no drones");
  std::vector<DroneFlight> drones = s.formation ? PlanFormation(s) : PlanWaypoints(s);
  double end = 0.0;
  for (const DroneFlight& d : drones) end = std::max(end, d.position.duration());
  end = std::max(end + s.final_hover_s, s.min_duration_s);
  if (!(end <= kMaxFlightDurationS)) {
    PlanError(s, fmt::format("the flight would last {:.4g} s; the simulator flies at most {:g} s",
                             end, kMaxFlightDurationS));
  }
  for (DroneFlight& d : drones) d.position.AppendHover(end - d.position.duration());
  try {
    Flight flight(std::move(drones), s.yaw_dynamics);
    if (s.min_separation_m > 0.0 && flight.size() > 1) {
      const SeparationReport r = MinSeparation(flight);
      if (r.min_distance_m < s.min_separation_m) {
        PlanError(s, "drones " + std::to_string(r.a) + " and " + std::to_string(r.b) +
                         " come within " + std::to_string(r.min_distance_m) +
                         " m at t=" + std::to_string(r.t) + " s (min_separation_m " +
                         std::to_string(s.min_separation_m) + ")");
      }
    }
    return flight;
  } catch (const std::invalid_argument& e) {
    PlanError(s, e.what());
  }
}

SeparationReport MinSeparation(const Flight& flight, double dt) {
  SeparationReport r;
  r.min_distance_m = std::numeric_limits<double>::infinity();
  const size_t n = flight.size();
  std::vector<Eigen::Vector3d> p(n);
  const int64_t steps = static_cast<int64_t>(std::floor(flight.duration() / dt)) + 1;
  for (int64_t k = 0; k <= steps; ++k) {
    const double t = std::min(k * dt, flight.duration());
    for (size_t i = 0; i < n; ++i) p[i] = flight.position(i).Position(t);
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = i + 1; j < n; ++j) {
        const double d = (p[i] - p[j]).norm();
        if (d < r.min_distance_m) r = {d, t, flight.ids()[i], flight.ids()[j]};
      }
    }
  }
  return r;
}

}  // namespace swarmfuse::sim
