// The options table: every run-config option declared once, with its YAML
// path, its place in RunConfig, its documentation and its valid values.
//
// The table drives the YAML reader (ReadOptions, used by ParseRunConfig),
// validation (ValidateOptions), `swarmfuse config` (OptionsYaml) and the
// generated docs/estimator-config.md (OptionsMarkdown); a test fails when the
// committed doc differs from the generated one.
#ifndef SWARMFUSE_APPS_OPTIONS_TABLE_H_
#define SWARMFUSE_APPS_OPTIONS_TABLE_H_

#include <functional>
#include <string>
#include <vector>

#include "apps/run_config.h"
#include "io/yaml_field.h"

namespace swarmfuse::apps {

struct Option {
  std::string path;   // dotted YAML path: "estimator.keyframes.td0_m"
  std::string valid;  // the valid values, for people: "> 0", "drop | merge"
  std::string doc;
  // Reads the (present) field into *c, or reports through the field.
  std::function<void(const io::YamlField&, RunConfig*)> read;
  // The value in c as YAML ("0.4", "merge", "{0: 1.25}").
  std::function<std::string(const RunConfig&)> value;
  // Empty when the value in c is valid, else why not ("must be > 0").
  std::function<std::string(const RunConfig&)> check;
};

// Every option, grouped by section, in documentation order.
const std::vector<Option>& RunConfigOptions();

// Reads every option present under `root` (a run config's top level, whose
// other keys, e.g. `preset`, the caller handles) into *c. Unknown keys in
// the sections are errors; values are checked as they are read.
void ReadOptions(const io::YamlField& root, RunConfig* c);
// The top-level keys the table reads ("estimator", "comm", "threads", ...).
std::vector<std::string> OptionTopLevelKeys();

// Throws ConfigError naming the first option whose value is invalid.
void ValidateOptions(const RunConfig& c);

// The effective options of c as a YAML run config (every option, nested by
// section); ParseRunConfig reads it back to c's options.
std::string OptionsYaml(const RunConfig& c);

// docs/estimator-config.md: the presets and a table per section, with each
// option's default (the proposed preset), valid values and meaning.
std::string OptionsMarkdown();

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_OPTIONS_TABLE_H_
