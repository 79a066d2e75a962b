#include "factors/loss.h"

#include <cmath>
#include <stdexcept>

#include "core/enum_names.h"

namespace swarmfuse {
namespace {

constexpr EnumName<LossKind> kLossNames[] = {
    {LossKind::kNone, "none"}, {LossKind::kHuber, "huber"}, {LossKind::kCauchy, "cauchy"}};

}  // namespace

std::unique_ptr<ceres::LossFunction> MakeLoss(const LossOptions& options) {
  if (options.kind == LossKind::kNone) return nullptr;
  if (!(options.scale > 0.0) || !std::isfinite(options.scale)) {
    throw std::invalid_argument(LossKindName(options.kind) +
                                " loss scale must be positive and finite, got " +
                                std::to_string(options.scale));
  }
  switch (options.kind) {
    case LossKind::kHuber:
      return std::make_unique<ceres::HuberLoss>(options.scale);
    case LossKind::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(options.scale);
    case LossKind::kNone:
      break;
  }
  return nullptr;
}

std::string LossKindName(LossKind kind) { return EnumToName(kLossNames, kind); }

std::optional<LossKind> LossKindFromString(std::string_view name) {
  return EnumFromName(kLossNames, name);
}

LossKind ParseLossKind(std::string_view name) { return ParseEnum(kLossNames, name, "loss"); }

}  // namespace swarmfuse
