// Robust losses, selectable per factor kind from configuration.
//
// Every factor's residual is whitened, so `scale` is in units of σ: Huber with
// scale 1.345 is quadratic up to 1.345σ and linear beyond.
#ifndef SWARMFUSE_FACTORS_LOSS_H_
#define SWARMFUSE_FACTORS_LOSS_H_

#include <ceres/loss_function.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace swarmfuse {

enum class LossKind { kNone, kHuber, kCauchy };

struct LossOptions {
  LossKind kind = LossKind::kNone;
  double scale = 1.0;  // whitened-residual norm where the loss turns robust
};

// nullptr for kNone (Ceres then uses the plain squared loss). Throws
// std::invalid_argument when a robust kind has a non-positive or non-finite
// scale.
std::unique_ptr<ceres::LossFunction> MakeLoss(const LossOptions& options);

// "none", "huber", "cauchy".
std::string LossKindName(LossKind kind);
// A loss as a value, evaluated inline: ρ(s), ρ'(s), ρ''(s) exactly as Ceres'
// HuberLoss and CauchyLoss compute them, term for term, so results do not
// change. Kernels that apply a loss per measurement inside one residual block
// (PairStackFactor) use it: the virtual call and the generic robustify per
// measurement were about a sixth of a window's solve.
class InlineLoss {
 public:
  InlineLoss() = default;  // kNone
  // Throws std::invalid_argument as MakeLoss does.
  explicit InlineLoss(const LossOptions& options);

  LossKind kind() const { return kind_; }
  // The loss is its plain square at s (ρ = s, ρ' = 1): kNone everywhere, Huber
  // in its quadratic part. Callers skip the reweighting there.
  bool IsQuadraticAt(double s) const {
    return kind_ == LossKind::kNone || (kind_ == LossKind::kHuber && s <= b_);
  }
  void Evaluate(double s, double rho[3]) const {
    if (kind_ == LossKind::kCauchy) {
      const double sum = 1.0 + s * c_;
      const double inv = 1.0 / sum;
      rho[0] = b_ * std::log(sum);
      rho[1] = std::max(std::numeric_limits<double>::min(), inv);
      rho[2] = -c_ * (inv * inv);
    } else if (kind_ == LossKind::kHuber && s > b_) {
      const double r = std::sqrt(s);
      rho[0] = 2.0 * a_ * r - b_;
      rho[1] = std::max(std::numeric_limits<double>::min(), a_ / r);
      rho[2] = -rho[1] / (2.0 * s);
    } else {  // kNone, or Huber's quadratic part
      rho[0] = s;
      rho[1] = 1.0;
      rho[2] = 0.0;
    }
  }

 private:
  LossKind kind_ = LossKind::kNone;
  double a_ = 1.0, b_ = 1.0, c_ = 1.0;  // scale, scale², 1/scale²
};

// Near zero every loss is its own quadratic (relative error O(s/scale²)), and
// ρ(s)/s is lost to rounding: Cauchy's log(1 + s/c²) is exactly 0 for s below
// ~1e-16·c². So below |r| = 1e-4 (whitened) a part passes as is.
inline constexpr double kRobustMinSquaredNorm = 1e-8;

// The in-block weights of a part (factors/stacked_factor.h) with s = ‖r‖²
// and loss values ρ: w = √(ρ/s) and dw = w'(s). false where the part passes
// unchanged.
inline bool RobustWeights(double s, const double rho[3], double* w, double* dw) {
  if (!(rho[0] > 0.0)) return false;
  if (rho[0] == s && rho[1] == 1.0) return false;  // e.g. Huber inside its quadratic part
  *w = std::sqrt(rho[0] / s);
  *dw = (rho[1] * s - rho[0]) / (2.0 * s * s * *w);
  return true;
}

// The weights of an M-row part r under `loss`: s = ‖r‖², then RobustWeights.
// false where the part passes unchanged (near zero, or where the loss is
// quadratic). Shared by RobustifyPairPart and the range kernel.
template <int M>
inline bool PartWeights(const InlineLoss& loss, const double* r, double* s, double* w, double* dw) {
  *s = 0;
  for (int i = 0; i < M; ++i) *s += r[i] * r[i];
  if (*s < kRobustMinSquaredNorm || loss.IsQuadraticAt(*s)) return false;
  double rho[3];
  loss.Evaluate(*s, rho);
  return RobustWeights(*s, rho, w, dw);
}

// Case-insensitive; std::nullopt on an unknown name.
std::optional<LossKind> LossKindFromString(std::string_view name);
// As above, but throws std::invalid_argument naming the bad value and the
// valid ones, e.g. `unknown loss "hubr" (expected one of: none, huber,
// cauchy)`. Config readers catch it and prefix file, line and field.
LossKind ParseLossKind(std::string_view name);

}  // namespace swarmfuse

#endif  // SWARMFUSE_FACTORS_LOSS_H_
