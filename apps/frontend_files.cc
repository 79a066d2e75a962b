#include "apps/frontend_files.h"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "io/csv_reader.h"
#include "io/log_error.h"
#include "io/yaml_field.h"

namespace swarmfuse::apps {

FrontendCameraFile ReadCameraYaml(const std::filesystem::path& path) {
  const io::YamlDocument doc = io::YamlDocument::Load(path.string());
  const io::YamlField root = doc.root();
  root.ExpectMap({"camera"});
  const io::YamlField c = root["camera"];
  if (!c.present()) root.Fail("required key 'camera' is missing");
  c.ExpectMap({"fx", "fy", "cx", "cy", "width", "height", "p_body_camera", "q_body_camera",
               "baseline_m", "disparity_std_px", "depth_focal_px"});
  FrontendCameraFile out;
  auto positive = [&](const char* key, double* v, bool required) {
    if (!c.Has(key)) {
      if (required) c[key].Fail("required key is missing");
      return;
    }
    *v = c[key].Double();
    if (!(*v > 0.0) || *v > 1e6) c[key].Fail(fmt::format("must be in (0, 1e6], got {}", *v));
  };
  CameraModel& cam = out.camera;
  positive("fx", &cam.fx, true);
  positive("fy", &cam.fy, true);
  double w = 0, h = 0;
  positive("width", &w, true);
  positive("height", &h, true);
  if (w != std::floor(w) || h != std::floor(h))
    c["width"].Fail("width and height must be integers");
  cam.width = static_cast<int>(w);
  cam.height = static_cast<int>(h);
  for (const char* key : {"cx", "cy"}) {
    if (!c.Has(key)) c[key].Fail("required key is missing");
    double v = c[key].Double();
    if (std::abs(v) > 1e6) c[key].Fail("must be within 1e6 px");
    (key[1] == 'x' ? cam.cx : cam.cy) = v;
  }
  if (!c.Has("p_body_camera")) c["p_body_camera"].Fail("required key is missing");
  cam.p_body_camera = c["p_body_camera"].Vec3();
  const io::YamlField q = c["q_body_camera"];
  if (!q.present()) q.Fail("required key is missing");
  if (!q.IsSequence() || q.size() != 4) q.Fail("expected [qx, qy, qz, qw]");
  const Eigen::Quaterniond qq(q[3].Double(), q[0].Double(), q[1].Double(), q[2].Double());
  if (std::abs(qq.norm() - 1.0) > 1e-3) q.Fail(fmt::format("norm {} is not 1", qq.norm()));
  cam.q_body_camera = qq.normalized();
  positive("baseline_m", &out.baseline_m, false);
  positive("disparity_std_px", &out.disparity_std_px, false);
  positive("depth_focal_px", &out.depth_focal_px, false);
  return out;
}

std::string CameraYamlText(const FrontendCameraFile& f) {
  const CameraModel& c = f.camera;
  const Eigen::Quaterniond& q = c.q_body_camera;
  return fmt::format(
      "# The frontend's camera (docs/frontend.md): pinhole model, extrinsics body <- camera,\n"
      "# stereo depth noise sigma_z = z^2 * disparity_std_px / (depth_focal_px * baseline_m).\n"
      "camera:\n  fx: {}\n  fy: {}\n  cx: {}\n  cy: {}\n  width: {}\n  height: {}\n"
      "  p_body_camera: [{}, {}, {}]\n  q_body_camera: [{}, {}, {}, {}]\n"
      "  baseline_m: {}\n  disparity_std_px: {}\n  depth_focal_px: {}\n",
      c.fx, c.fy, c.cx, c.cy, c.width, c.height, c.p_body_camera.x(), c.p_body_camera.y(),
      c.p_body_camera.z(), q.x(), q.y(), q.z(), q.w(), f.baseline_m, f.disparity_std_px,
      f.depth_focal_px);
}

std::vector<ImageRow> ReadImagesCsv(const std::filesystem::path& path) {
  const std::optional<std::string> text = io::ReadFileText(path);
  if (!text) throw io::LogError({path.string(), 0, "", "cannot open the file"});
  io::IssueSink sink = io::IssueSink::Throwing();
  io::CsvReader csv(path.string(), *text, sink);
  std::vector<ImageRow> rows;
  if (!csv.ReadHeader()) return rows;
  const int ct = csv.Require("t"), cc = csv.Require("color"), cd = csv.Require("depth");
  const int cq[4] = {csv.Find("qx"), csv.Find("qy"), csv.Find("qz"), csv.Find("qw")};
  const bool has_q = cq[0] >= 0 || cq[1] >= 0 || cq[2] >= 0 || cq[3] >= 0;
  if (has_q && (cq[0] < 0 || cq[1] < 0 || cq[2] < 0 || cq[3] < 0)) {
    sink.Error({path.string(), csv.header_line(), "qx,qy,qz,qw", "give all four or none"});
  }
  csv.WarnUnknownColumns({"t", "color", "depth", "qx", "qy", "qz", "qw", "observer"});
  while (csv.Next()) {
    ImageRow r;
    r.line = csv.line();
    csv.GetDouble(ct, r.t);
    r.color = std::string(csv.Field(cc));
    r.depth = std::string(csv.Field(cd));
    if (has_q) {
      double v[4];
      for (int k = 0; k < 4; ++k) csv.GetDouble(cq[k], v[k]);
      r.q = Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
      if (std::abs(r.q.norm() - 1.0) > 1e-3) {
        sink.Error({path.string(), r.line, "qx,qy,qz,qw", "quaternion norm is not 1"});
      }
      r.q.normalize();
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

void LoadImagePair(const std::filesystem::path& dir, const ImageRow& row, const CameraModel& cam,
                   cv::Mat* color, cv::Mat* depth) {
  const std::filesystem::path cp = dir / row.color, dp = dir / row.depth;
  std::error_code ec;
  for (const auto& p : {cp, dp}) {
    if (!std::filesystem::is_regular_file(p, ec)) {
      throw std::runtime_error(p.string() + ": image file not found (images.csv line " +
                               std::to_string(row.line) + ")");
    }
  }
  *color = cv::imread(cp.string(), cv::IMREAD_COLOR);
  if (color->empty()) throw std::runtime_error(cp.string() + ": not a readable image (corrupt?)");
  *depth = cv::imread(dp.string(), cv::IMREAD_ANYDEPTH);
  if (depth->empty()) throw std::runtime_error(dp.string() + ": not a readable image (corrupt?)");
  if (depth->type() != CV_16UC1) {
    throw std::runtime_error(dp.string() + ": depth must be a 16-bit one-channel image (mm), got " +
                             cv::typeToString(depth->type()));
  }
  for (const auto& [p, m] : {std::pair{cp, color}, std::pair{dp, depth}}) {
    if (m->cols != cam.width || m->rows != cam.height) {
      throw std::runtime_error(fmt::format("{}: image is {}x{}, camera.yaml says {}x{}", p.string(),
                                           m->cols, m->rows, cam.width, cam.height));
    }
  }
}

}  // namespace swarmfuse::apps
