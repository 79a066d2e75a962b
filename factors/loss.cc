#include "factors/loss.h"

#include <cmath>
#include <stdexcept>

#include "core/enum_names.h"

namespace swarmfuse {
namespace {

constexpr EnumName<LossKind> kLossNames[] = {
    {LossKind::kNone, "none"}, {LossKind::kHuber, "huber"}, {LossKind::kCauchy, "cauchy"}};

void ValidateScale(const LossOptions& options) {
  if (options.kind == LossKind::kNone) return;
  if (!(options.scale > 0.0) || !std::isfinite(options.scale)) {
    throw std::invalid_argument(LossKindName(options.kind) +
                                " loss scale must be positive and finite, got " +
                                std::to_string(options.scale));
  }
}

}  // namespace

InlineLoss::InlineLoss(const LossOptions& options) : kind_(options.kind) {
  ValidateScale(options);
  if (kind_ == LossKind::kNone) return;
  a_ = options.scale;
  b_ = a_ * a_;
  c_ = 1.0 / b_;
}

std::unique_ptr<ceres::LossFunction> MakeLoss(const LossOptions& options) {
  if (options.kind == LossKind::kNone) return nullptr;
  ValidateScale(options);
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
