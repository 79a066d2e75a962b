#include "factors/jacobian_mode.h"

#include "core/enum_names.h"

namespace swarmfuse {
namespace {

constexpr EnumName<JacobianMode> kNames[] = {{JacobianMode::kAnalytic, "analytic"},
                                             {JacobianMode::kAutoDiff, "autodiff"}};

}  // namespace

std::string JacobianModeName(JacobianMode mode) { return EnumToName(kNames, mode); }

std::optional<JacobianMode> JacobianModeFromString(std::string_view name) {
  return EnumFromName(kNames, name);
}

JacobianMode ParseJacobianMode(std::string_view name) {
  return ParseEnum(kNames, name, "jacobian mode");
}

}  // namespace swarmfuse
