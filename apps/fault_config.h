// The `faults:` axis of an experiment (docs/robustness.md): named fault
// settings, each run beside the clean run on the same seeds.
#ifndef SWARMFUSE_APPS_FAULT_CONFIG_H_
#define SWARMFUSE_APPS_FAULT_CONFIG_H_

#include <string>
#include <vector>

#include "apps/run_config.h"
#include "io/yaml_field.h"
#include "sim/faults.h"

namespace swarmfuse::apps {

struct ExperimentFault {
  std::string name;  // "clean" for the first, always present
  sim::FaultOptions options;
  bool operator==(const ExperimentFault& o) const { return name == o.name; }
};

// "clean" followed by the entries of a `faults:` list (each a mapping of
// the fields of docs/robustness.md). The field's report gets "file:line:col:
// field 'faults[i].x': ..." for an unknown field, a bad value or a repeated
// name (an absent field: no faults).
std::vector<ExperimentFault> ParseFaults(const io::YamlField& node);

// The run configuration with the fault's network part applied (loss,
// duplicates, reordering on every link). Throws ConfigError when the fault
// needs the link model and `config` has it off.
RunConfig WithNetworkFaults(RunConfig config, const ExperimentFault& fault);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_FAULT_CONFIG_H_
