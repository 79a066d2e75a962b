#include "factors/stacked_factor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace swarmfuse {

StackedFactor::StackedFactor(std::vector<Part> parts) : parts_(std::move(parts)) {
  if (parts_.empty()) throw std::invalid_argument("StackedFactor: no parts");
  for (size_t i = 0; i < parts_.size(); ++i) {
    if (!parts_[i].cost) throw std::invalid_argument("StackedFactor: part without a cost");
  }
  std::vector<int32_t> sizes = parts_.front().cost->parameter_block_sizes();
  if (parts_.front().reversed) std::reverse(sizes.begin(), sizes.end());
  int rows = 0;
  for (size_t i = 0; i < parts_.size(); ++i) {
    std::vector<int32_t> own = parts_[i].cost->parameter_block_sizes();
    if (parts_[i].reversed) {
      if (own.size() != 2) {
        throw std::invalid_argument("StackedFactor: reversed part " + std::to_string(i) +
                                    " must have two parameter blocks");
      }
      std::reverse(own.begin(), own.end());
    }
    if (own != sizes) {
      throw std::invalid_argument("StackedFactor: part " + std::to_string(i) +
                                  " has other parameter blocks than part 0");
    }
    offsets_.push_back(rows);
    rows += parts_[i].cost->num_residuals();
  }
  offsets_.push_back(rows);  // sentinel: part i has offsets_[i + 1] − offsets_[i] rows
  set_num_residuals(rows);
  *mutable_parameter_block_sizes() = sizes;
}

void RobustifyPart(const ceres::LossFunction& loss, int m, const std::vector<int32_t>& sizes,
                   double* r, double** jacobians) {
  double s = 0;
  for (int i = 0; i < m; ++i) s += r[i] * r[i];
  if (s < kRobustMinSquaredNorm) return;
  double rho[3];
  loss.Evaluate(s, rho);
  double w, dw;
  if (!RobustWeights(s, rho, &w, &dw)) return;
  for (int i = 0; i < m; ++i) r[i] *= w;
  if (!jacobians) return;
  // With r̃ = w·r already applied, 2w'·r·(rᵀJ) = (2w'/w)·r̃·(rᵀJ).
  const double k = 2.0 * dw / w;
  for (size_t b = 0; b < sizes.size(); ++b) {
    double* J = jacobians[b];
    if (!J) continue;
    const int n = sizes[b];
    if (m == 1) {  // ranges: a plain rescale, (w + 2w's)·J
      const double f = w + 2.0 * dw * s;
      for (int c = 0; c < n; ++c) J[c] *= f;
      continue;
    }
    // rᵀJ, one entry per parameter of the block (at the unscaled r = r̃/w).
    std::array<double, 16> rtj_inline;
    std::vector<double> rtj_heap;
    double* rtj = rtj_inline.data();
    if (n > 16) {
      rtj_heap.resize(n);
      rtj = rtj_heap.data();
    }
    for (int c = 0; c < n; ++c) {
      double acc = 0;
      for (int i = 0; i < m; ++i) acc += r[i] * J[i * n + c];
      rtj[c] = acc / w;
    }
    for (int i = 0; i < m; ++i) {
      for (int c = 0; c < n; ++c) J[i * n + c] = w * J[i * n + c] + k * r[i] * rtj[c];
    }
  }
}

bool StackedFactor::Evaluate(double const* const* parameters, double* residuals,
                             double** jacobians) const {
  const std::vector<int32_t>& sizes = parameter_block_sizes();
  const size_t nb = sizes.size();
  // Part-local Jacobian pointers: the part's rows are contiguous in each
  // row-major block, so they are views into Ceres' own buffers.
  std::array<double*, 8> inline_ptrs{};
  std::vector<double*> heap_ptrs;
  double** part_jac = nullptr;
  if (jacobians) {
    part_jac = inline_ptrs.data();
    if (nb > inline_ptrs.size()) {
      heap_ptrs.resize(nb);
      part_jac = heap_ptrs.data();
    }
  }
  for (size_t p = 0; p < parts_.size(); ++p) {
    const int r0 = offsets_[p];
    const int m = offsets_[p + 1] - r0;
    const bool rev = parts_[p].reversed;
    if (jacobians) {
      for (size_t b = 0; b < nb; ++b) {
        const size_t from = rev ? nb - 1 - b : b;  // the stack's block feeding the part's b
        part_jac[b] =
            jacobians[from] ? jacobians[from] + static_cast<size_t>(r0) * sizes[from] : nullptr;
      }
    }
    const double* swapped[2];
    const double* const* params = parameters;
    if (rev) {
      swapped[0] = parameters[1];
      swapped[1] = parameters[0];
      params = swapped;
    }
    if (!parts_[p].cost->Evaluate(params, residuals + r0, part_jac)) return false;
    if (parts_[p].loss && !(parts_[p].loss_negative_only && m == 1 && residuals[r0] > 0.0)) {
      RobustifyPart(*parts_[p].loss, m, parts_[p].cost->parameter_block_sizes(), residuals + r0,
                    part_jac);
    }
  }
  return true;
}

}  // namespace swarmfuse
