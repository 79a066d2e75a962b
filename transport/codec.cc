#include "transport/codec.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

namespace swarmfuse::transport {
namespace {

uint16_t WireId(DroneId d, const char* what) {
  if (d < 0 || d > kMaxWireDroneId) {
    throw std::invalid_argument(
        fmt::format("{} id {} does not fit the wire (0..{})", what, d, kMaxWireDroneId));
  }
  return static_cast<uint16_t>(d);
}

template <size_t N>
bool Finite(const float (&a)[N]) {
  for (float x : a) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

Eigen::Vector3d Vec(const float (&a)[3]) { return {a[0], a[1], a[2]}; }

void Put(const Eigen::Vector3d& v, float (&a)[3]) {
  for (int i = 0; i < 3; ++i) a[i] = static_cast<float>(v[i]);
}

// Fills `r` with a reject; returns false so checks read `if (!ok) return`.
bool Fail(DecodeResult* r, Reject why, std::string detail) {
  r->reject = why;
  r->detail = std::move(detail);
  return false;
}

bool KnownPeer(const DecodeContext& c, DroneId d) { return c.drones.count(d) > 0; }

bool DecodeVio(const WireBroadcast& w, const DecodeContext& c, Packet* p, DecodeResult* r) {
  if (!(w.flags & kFlagHasVio)) return true;
  if (!Finite(w.p) || !Finite(w.q) || !Finite(w.v)) {
    return Fail(r, Reject::kNonFinite, "VIO: a non-finite position, attitude or velocity");
  }
  VioSample s;
  s.t = w.t;
  s.drone = p->sender;
  s.p = Vec(w.p);
  s.v = Vec(w.v);
  const Eigen::Vector4d q(w.q[0], w.q[1], w.q[2], w.q[3]);
  if (s.p.cwiseAbs().maxCoeff() > c.max_abs_position_m || s.v.norm() > c.max_speed_mps) {
    return Fail(r, Reject::kOutOfRange, "VIO: position or velocity beyond any flight");
  }
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    return Fail(r, Reject::kBadQuaternion, fmt::format("VIO: quaternion norm {:.6f}", q.norm()));
  }
  s.q = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
  p->vio = s;
  return true;
}

bool DecodeRanges(const WireBroadcast& w, const DecodeContext& c, Packet* p, DecodeResult* r) {
  for (uint32_t i = 0; i < w.ranges._length; ++i) {
    const WireRange& x = w.ranges._buffer[i];
    if (!std::isfinite(x.dt) || !std::isfinite(x.range_m) || !std::isfinite(x.std_m)) {
      return Fail(r, Reject::kNonFinite, fmt::format("range {}: a non-finite number", i));
    }
    if (!KnownPeer(c, x.to) || x.to == p->sender) {
      return Fail(r, Reject::kUnknownDrone,
                  fmt::format("range {}: to={} is not another drone of this swarm", i, x.to));
    }
    if (std::abs(x.dt) > c.max_dt_s || x.range_m < 0 || x.range_m > c.max_range_m ||
        x.std_m > c.max_range_m) {
      return Fail(
          r, Reject::kOutOfRange,
          fmt::format("range {}: dt={} s, range={} m, std={} m", i, x.dt, x.range_m, x.std_m));
    }
    UwbRange u;
    u.t = w.t + x.dt;
    u.from = p->sender;
    u.to = x.to;
    u.range_m = x.range_m;
    u.std_m = x.std_m > 0 ? x.std_m : kUnknown;
    u.from_antenna = x.from_antenna;
    u.to_antenna = x.to_antenna;
    p->ranges.push_back(u);
  }
  return true;
}

bool CheckCovariance(const Eigen::Matrix3d& cov, const DecodeContext& c) {
  const double lo = cov.diagonal().minCoeff(), hi = cov.diagonal().maxCoeff();
  if (lo < c.min_variance_m2 || hi > c.max_variance_m2) return false;
  Eigen::LLT<Eigen::Matrix3d> llt(cov);
  return llt.info() == Eigen::Success && llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 0.0;
}

bool DecodeDetections(const WireBroadcast& w, const DecodeContext& c, Packet* p, DecodeResult* r) {
  for (uint32_t i = 0; i < w.detections._length; ++i) {
    const WireDetection& x = w.detections._buffer[i];
    if (!std::isfinite(x.dt) || !Finite(x.p) || !Finite(x.cov)) {
      return Fail(r, Reject::kNonFinite, fmt::format("detection {}: a non-finite number", i));
    }
    if ((x.target != kAnonymousDrone && !KnownPeer(c, x.target)) || x.target == p->sender) {
      return Fail(r, Reject::kUnknownDrone,
                  fmt::format("detection {}: target={} is not another drone", i, x.target));
    }
    Detection d;
    d.t = w.t + x.dt;
    d.observer = p->sender;
    d.target = x.target;
    d.p = Vec(x.p);
    if (std::abs(x.dt) > c.max_dt_s || d.p.cwiseAbs().maxCoeff() > c.max_abs_position_m) {
      return Fail(r, Reject::kOutOfRange, fmt::format("detection {}: dt or position", i));
    }
    const float* k = x.cov;
    d.cov << k[0], k[1], k[2], k[1], k[3], k[4], k[2], k[4], k[5];
    if (!CheckCovariance(d.cov, c)) {
      return Fail(r, Reject::kBadCovariance,
                  fmt::format("detection {}: covariance not positive definite or absurd", i));
    }
    p->detections.push_back(d);
  }
  return true;
}

bool DecodeHeights(const WireBroadcast& w, const DecodeContext& c, Packet* p, DecodeResult* r) {
  for (uint32_t i = 0; i < w.heights._length; ++i) {
    const WireHeight& x = w.heights._buffer[i];
    if (!std::isfinite(x.dt) || !std::isfinite(x.range_m) || !std::isfinite(x.std_m)) {
      return Fail(r, Reject::kNonFinite, fmt::format("height {}: a non-finite number", i));
    }
    if (std::abs(x.dt) > c.max_dt_s || x.range_m < 0 || x.range_m > c.max_range_m ||
        x.std_m > c.max_range_m) {
      return Fail(
          r, Reject::kOutOfRange,
          fmt::format("height {}: dt={} s, range={} m, std={} m", i, x.dt, x.range_m, x.std_m));
    }
    HeightSample h;
    h.t = w.t + x.dt;
    h.drone = p->sender;
    h.range_m = x.range_m;
    h.std_m = x.std_m > 0 ? x.std_m : kUnknown;
    p->heights.push_back(h);
  }
  return true;
}

// The sequences' lengths within the wire limits, each with its data.
bool CheckSequences(const WireBroadcast& w, DecodeResult* r) {
  if (w.ranges._length > kMaxRangesPerPacket || w.detections._length > kMaxDetectionsPerPacket ||
      w.heights._length > kMaxHeightsPerPacket) {
    return Fail(r, Reject::kOversize,
                fmt::format("{} ranges, {} detections and {} heights (at most {}, {} and {})",
                            w.ranges._length, w.detections._length, w.heights._length,
                            kMaxRangesPerPacket, kMaxDetectionsPerPacket, kMaxHeightsPerPacket));
  }
  if ((w.ranges._length > 0 && !w.ranges._buffer) ||
      (w.detections._length > 0 && !w.detections._buffer) ||
      (w.heights._length > 0 && !w.heights._buffer)) {
    return Fail(r, Reject::kOversize, "a sequence with a length but no data");
  }
  return true;
}

}  // namespace

const char* RejectName(Reject r) {
  switch (r) {
    case Reject::kOversize:
      return "oversize";
    case Reject::kUnknownDrone:
      return "unknown_drone";
    case Reject::kOwnId:
      return "own_id";
    case Reject::kNonFinite:
      return "non_finite";
    case Reject::kOutOfRange:
      return "out_of_range";
    case Reject::kBadQuaternion:
      return "bad_quaternion";
    case Reject::kBadCovariance:
      return "bad_covariance";
    case Reject::kBadFlags:
      return "bad_flags";
    case Reject::kTimeBackwards:
      return "time_backwards";
    case Reject::kClockSkew:
      return "clock_skew";
    case Reject::kMalformed:
      return "malformed";
    case Reject::kCount:
      break;
  }
  return "none";
}

WireSample::WireSample(const Packet& packet) {
  if (packet.ranges.size() > kMaxRangesPerPacket ||
      packet.detections.size() > kMaxDetectionsPerPacket ||
      packet.heights.size() > kMaxHeightsPerPacket) {
    throw std::invalid_argument("packet holds more measurements than the wire allows");
  }
  sample_.t = packet.t;
  sample_.seq = packet.seq;
  sample_.sender = WireId(packet.sender, "sender");
  if (packet.vio) {
    sample_.flags = kFlagHasVio;
    Put(packet.vio->p, sample_.p);
    Put(packet.vio->v, sample_.v);
    const auto& q = packet.vio->q;
    const double c[4] = {q.x(), q.y(), q.z(), q.w()};
    for (int i = 0; i < 4; ++i) sample_.q[i] = static_cast<float>(c[i]);
  }
  for (const auto& r : packet.ranges) {
    WireRange x{};
    x.dt = static_cast<float>(r.t - packet.t);
    x.range_m = static_cast<float>(r.range_m);
    x.std_m = std::isfinite(r.std_m) ? static_cast<float>(r.std_m) : 0.0f;
    x.to = WireId(r.to, "range peer");
    x.from_antenna = static_cast<uint8_t>(r.from_antenna);
    x.to_antenna = static_cast<uint8_t>(r.to_antenna);
    ranges_.push_back(x);
  }
  for (const auto& d : packet.detections) {
    WireDetection x{};
    x.dt = static_cast<float>(d.t - packet.t);
    Put(d.p, x.p);
    const double c[6] = {d.cov(0, 0), d.cov(0, 1), d.cov(0, 2),
                         d.cov(1, 1), d.cov(1, 2), d.cov(2, 2)};
    for (int i = 0; i < 6; ++i) x.cov[i] = static_cast<float>(c[i]);
    x.target = d.target == kAnonymousDrone ? int16_t{-1}
                                           : static_cast<int16_t>(WireId(d.target, "target"));
    detections_.push_back(x);
  }
  for (const auto& h : packet.heights) {
    WireHeight x{};
    x.dt = static_cast<float>(h.t - packet.t);
    x.range_m = static_cast<float>(h.range_m);
    x.std_m = std::isfinite(h.std_m) ? static_cast<float>(h.std_m) : 0.0f;
    heights_.push_back(x);
  }
  Relink();
}

void WireSample::Relink() {
  sample_.ranges._buffer = ranges_.data();
  sample_.ranges._length = sample_.ranges._maximum = static_cast<uint32_t>(ranges_.size());
  sample_.ranges._release = false;
  sample_.detections._buffer = detections_.data();
  sample_.detections._length = sample_.detections._maximum =
      static_cast<uint32_t>(detections_.size());
  sample_.detections._release = false;
  sample_.heights._buffer = heights_.data();
  sample_.heights._length = sample_.heights._maximum = static_cast<uint32_t>(heights_.size());
  sample_.heights._release = false;
}

DecodeResult Decode(const WireBroadcast& w, const DecodeContext& c) {
  DecodeResult r;
  Packet p;
  p.sender = w.sender;
  p.seq = w.seq;
  p.t = w.t;
  if (!CheckSequences(w, &r)) return r;
  if (!KnownPeer(c, p.sender)) {
    Fail(&r, Reject::kUnknownDrone,
         fmt::format("sender {} is not a drone of this swarm", p.sender));
    return r;
  }
  if (p.sender == c.self) {
    Fail(&r, Reject::kOwnId, fmt::format("a sample claiming this drone's id {}", c.self));
    return r;
  }
  if (w.flags & ~kFlagHasVio) {
    Fail(&r, Reject::kBadFlags, fmt::format("flags 0x{:02x}", w.flags));
    return r;
  }
  if (!std::isfinite(w.t)) {
    Fail(&r, Reject::kNonFinite, "a non-finite stamp");
    return r;
  }
  if (!DecodeVio(w, c, &p, &r) || !DecodeRanges(w, c, &p, &r) || !DecodeDetections(w, c, &p, &r) ||
      !DecodeHeights(w, c, &p, &r)) {
    return r;
  }
  r.packet = std::move(p);
  return r;
}

size_t SerializedSize(size_t ranges, size_t detections, size_t heights) {
  // XCDR1 aligns each primitive to its size, from the start of the data.
  auto align = [](size_t off, size_t a) { return (off + a - 1) / a * a; };
  size_t off = 8 + 4 + 2 + 1;             // t, seq, sender, flags
  off = align(off, 4) + 4 * (3 + 4 + 3);  // p, q, v
  off += 4;                               // ranges length
  off += 16 * ranges;                     // dt, range, std, to, antennas: no padding
  off = align(off, 4) + 4;                // detections length
  for (size_t i = 0; i < detections; ++i) off = align(off, 4) + 4 * (1 + 3 + 6) + 2;
  off = align(off, 4) + 4;  // heights length
  off += 12 * heights;      // dt, range, std: no padding
  // The encapsulation header, and padding to a multiple of 4 (DDS pads the
  // serialized data; measured in dds_bus_test).
  return 4 + align(off, 4);
}

}  // namespace swarmfuse::transport
