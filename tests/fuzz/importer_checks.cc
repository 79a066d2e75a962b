// The importer fuzz targets: one input holds every file of a tiny dataset
// (SplitPieces), the importer reads it as `swarmfuse import` does, and a log
// it accepts must then pass the log validator.
#include <fmt/format.h>
#include <yaml-cpp/exceptions.h>

#include "io/importers/miluv_importer.h"
#include "io/importers/mrclam_importer.h"
#include "io/importers/murp_importer.h"
#include "io/log_error.h"
#include "io/log_reader.h"
#include "io/log_writer.h"
#include "tests/fuzz/fuzz_checks.h"

namespace swarmfuse::fuzz {
namespace fs = std::filesystem;

namespace {

// Writes the pieces of `packed` to `files` under a fresh `root`.
void WriteDataset(const fs::path& root, const std::vector<std::string>& files,
                  std::string_view packed) {
  fs::remove_all(root);
  fs::create_directories(root);
  const std::vector<std::string_view> pieces = SplitPieces(packed);
  for (size_t i = 0; i < files.size() && i < pieces.size(); ++i) {
    WriteText(root / files[i], pieces[i]);
  }
}

// Runs the importer; a refusal must be io::LogError or the documented
// std::runtime_error about the directory layout; an accepted log must
// validate.
Violation CheckImport(const std::function<importers::ImportResult()>& import) {
  importers::ImportResult result;
  try {
    result = import();
  } catch (const YAML::Exception& e) {
    return UnexpectedException(e, "io::LogError");
  } catch (const std::runtime_error&) {
    return std::nullopt;  // io::LogError, or a layout error naming the directory
  } catch (const std::exception& e) {
    return UnexpectedException(e, "io::LogError");
  }
  const fs::path out = ScratchDir() / "imported";
  try {
    io::WriteLog(result.log, out);
  } catch (const std::exception& e) {
    return "the importer made a log the writer refuses: " + std::string(e.what());
  }
  const io::ValidationReport report = io::ValidateLog(out);
  if (!report.ok()) {
    return "the importer made a log that does not validate: " +
           io::FormatIssue(report.errors.front());
  }
  return std::nullopt;
}

}  // namespace

importers::ImportResult ImportPackedMiluv(std::string_view packed) {
  const fs::path root = ScratchDir() / "miluv";
  WriteDataset(root,
               {"config/uwb/tags.yaml", "seq/ifo001/mocap.csv", "seq/ifo001/uwb_range.csv",
                "seq/ifo002/mocap.csv", "seq/ifo002/uwb_range.csv", "seq/ifo001/uwb_passive.csv"},
               packed);
  importers::MiluvOptions o;
  o.src = root / "seq";
  o.max_duration_s = 60;  // bounds the VIO synthesis
  return importers::ImportMiluv(o);
}

importers::ImportResult ImportPackedMurp(std::string_view packed) {
  const fs::path root = ScratchDir() / "murp";
  WriteDataset(root,
               {"parsed/13/13_base-1_targ-2_win-1_step-1.csv",
                "parsed/13/13_base-2_targ-1_win-1_step-1.csv"},
               packed);
  importers::MurpOptions o;
  o.src = root;
  o.trial = 13;
  o.max_duration_s = 60;
  return importers::ImportMurp(o);
}

importers::ImportResult ImportPackedMrclam(std::string_view packed) {
  const fs::path root = ScratchDir() / "mrclam";
  WriteDataset(
      root,
      {"Barcodes.dat", "Robot1_Groundtruth.dat", "Robot1_Odometry.dat", "Robot1_Measurement.dat",
       "Robot2_Groundtruth.dat", "Robot2_Odometry.dat", "Robot2_Measurement.dat"},
      packed);
  importers::MrclamOptions o;
  o.src = root;
  o.max_duration_s = 60;
  return importers::ImportMrclam(o);
}

Violation CheckMiluvImport(std::string_view packed) {
  return CheckImport([&] { return ImportPackedMiluv(packed); });
}
Violation CheckMurpImport(std::string_view packed) {
  return CheckImport([&] { return ImportPackedMurp(packed); });
}
Violation CheckMrclamImport(std::string_view packed) {
  return CheckImport([&] { return ImportPackedMrclam(packed); });
}

}  // namespace swarmfuse::fuzz
