// The reader contract of docs/robustness.md, as checks that the libFuzzer
// targets (fuzz_main.cc) and the regression test (fuzz_regression_test.cc)
// share: every input either reads correctly or is refused with a clear error
// (the reader's documented exception, naming file, line and field). A check
// returns the violation it found, or nothing; crashes, sanitizer reports and
// hangs are caught by the sanitizers and libFuzzer themselves.
#ifndef SWARMFUSE_TESTS_FUZZ_FUZZ_CHECKS_H_
#define SWARMFUSE_TESTS_FUZZ_FUZZ_CHECKS_H_

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/importers/import_report.h"

namespace swarmfuse::fuzz {

using Violation = std::optional<std::string>;

struct FuzzTarget {
  std::string name;  // "log_vio", ...; the corpus is tests/fuzz/corpus/<name>/
  std::function<Violation(std::string_view input)> check;
};

// Every target, in a fixed order.
const std::vector<FuzzTarget>& FuzzTargets();
const FuzzTarget* FindFuzzTarget(std::string_view name);

// A private scratch directory for this process (removed at exit).
std::filesystem::path ScratchDir();

// The pieces of a multi-file input: `input` split at lines "@@@@", one piece
// per file of a dataset (fewer pieces: the later files are absent).
std::vector<std::string_view> SplitPieces(std::string_view input);

// Writes `text` to `path`, creating parent directories.
void WriteText(const std::filesystem::path& path, std::string_view text);

// The checks behind the targets.
Violation CheckLogFile(const std::string& file, std::string_view text);
Violation CheckScenarioYaml(std::string_view text);
Violation CheckRunConfig(std::string_view text);
Violation CheckExperimentConfig(std::string_view text);
// The importer targets write the pieces of `packed` as a tiny dataset
// (file order in importer_checks.cc) and import it.
importers::ImportResult ImportPackedMiluv(std::string_view packed);
importers::ImportResult ImportPackedMurp(std::string_view packed);
importers::ImportResult ImportPackedMrclam(std::string_view packed);
Violation CheckMiluvImport(std::string_view packed);
Violation CheckMurpImport(std::string_view packed);
Violation CheckMrclamImport(std::string_view packed);

// The exception a reader is allowed to refuse an input with: nothing when
// `e` is one of them, else the violation. Shared by the check files.
Violation UnexpectedException(const std::exception& e, const char* allowed);

}  // namespace swarmfuse::fuzz

#endif  // SWARMFUSE_TESTS_FUZZ_FUZZ_CHECKS_H_
