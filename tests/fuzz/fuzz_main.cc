// One libFuzzer target per reader of outside input; SWARMFUSE_FUZZ_TARGET
// names it (tests/fuzz/CMakeLists.txt builds one executable per name).
// A contract violation aborts, so that libFuzzer records the input.
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const swarmfuse::fuzz::FuzzTarget* target =
      swarmfuse::fuzz::FindFuzzTarget(SWARMFUSE_FUZZ_TARGET);
  if (!target) {
    std::fprintf(stderr, "no fuzz target named %s\n", SWARMFUSE_FUZZ_TARGET);
    std::abort();
  }
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  if (const swarmfuse::fuzz::Violation v = target->check(input)) {
    std::fprintf(stderr, "contract violation in %s: %s\n", SWARMFUSE_FUZZ_TARGET, v->c_str());
    std::abort();
  }
  return 0;
}
