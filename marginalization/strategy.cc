#include "marginalization/strategy.h"

#include "core/enum_names.h"

namespace swarmfuse::marginalization {
namespace {

constexpr EnumName<MarginalizationStrategy> kNames[] = {
    {MarginalizationStrategy::kDrop, "drop"},
    {MarginalizationStrategy::kSchur, "schur"},
    {MarginalizationStrategy::kSchurFej, "schur_fej"}};

}  // namespace

std::string ToString(MarginalizationStrategy strategy) { return EnumToName(kNames, strategy); }

std::optional<MarginalizationStrategy> MarginalizationStrategyFromString(std::string_view name) {
  return EnumFromName(kNames, name);
}

MarginalizationStrategy ParseMarginalizationStrategy(std::string_view name) {
  return ParseEnum(kNames, name, "marginalization strategy");
}

}  // namespace swarmfuse::marginalization
