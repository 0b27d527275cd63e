// Test helper: analytic vs central-difference Jacobians of a ceres::CostFunction, both in tangent
// coordinates (7-dim blocks through PoseManifold, others Euclidean), i.e. J_ambient * PlusJacobian
// against d r(x (+) d) / dd.
#pragma once

#include "vins_estimator/factor/pose_manifold.h"
#include "vins_estimator/state_layout.h"

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <vector>

namespace vins_estimator {
namespace testing_support {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline int tangentSizeOf(int size) { return size == kPoseSize ? kPoseTangentSize : size; }

// Tangent Jacobians from the cost function's analytic ambient Jacobians.
inline std::vector<Eigen::MatrixXd> analyticTangentJacobians(const ceres::CostFunction& cost,
                                                             const std::vector<double*>& params) {
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  const int m = cost.num_residuals();
  std::vector<RowMajorMatrix> ambient(sizes.size());
  std::vector<double*> ptrs(sizes.size());
  for (size_t k = 0; k < sizes.size(); ++k) {
    ambient[k].setConstant(m, sizes[k], 1e300);  // must be overwritten
    ptrs[k] = ambient[k].data();
  }
  Eigen::VectorXd r(m);
  if (!cost.Evaluate(params.data(), r.data(), ptrs.data())) return {};
  const PoseManifold manifold;
  std::vector<Eigen::MatrixXd> tangent(sizes.size());
  for (size_t k = 0; k < sizes.size(); ++k) {
    if (sizes[k] == kPoseSize) {
      Eigen::Matrix<double, kPoseSize, kPoseTangentSize, Eigen::RowMajor> plus;
      manifold.PlusJacobian(params[k], plus.data());
      tangent[k] = ambient[k] * plus;
    } else {
      tangent[k] = ambient[k];
    }
  }
  return tangent;
}

inline Eigen::VectorXd evaluateResidual(const ceres::CostFunction& cost,
                                        const std::vector<double*>& params) {
  Eigen::VectorXd r(cost.num_residuals());
  if (!cost.Evaluate(params.data(), r.data(), nullptr)) {
    r.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  return r;
}

// Central differences of r(x_k (+) d) over each tangent coordinate of each block.
inline std::vector<Eigen::MatrixXd> numericTangentJacobians(const ceres::CostFunction& cost,
                                                            const std::vector<double*>& params,
                                                            double step = 1e-6) {
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  const int m = cost.num_residuals();
  const PoseManifold manifold;
  std::vector<Eigen::MatrixXd> result(sizes.size());
  for (size_t k = 0; k < sizes.size(); ++k) {
    const int tangent = tangentSizeOf(sizes[k]);
    result[k].resize(m, tangent);
    const std::vector<double> original(params[k], params[k] + sizes[k]);
    std::vector<double> perturbed(sizes[k]);
    for (int c = 0; c < tangent; ++c) {
      Eigen::VectorXd values[2];
      for (int side = 0; side < 2; ++side) {
        Eigen::VectorXd delta = Eigen::VectorXd::Zero(tangent);
        delta(c) = side == 0 ? step : -step;
        if (sizes[k] == kPoseSize) {
          manifold.Plus(original.data(), delta.data(), perturbed.data());
        } else {
          for (int i = 0; i < sizes[k]; ++i) perturbed[i] = original[i] + delta(i);
        }
        std::copy(perturbed.begin(), perturbed.end(), params[k]);
        values[side] = evaluateResidual(cost, params);
      }
      std::copy(original.begin(), original.end(), params[k]);
      result[k].col(c) = (values[0] - values[1]) / (2.0 * step);
    }
  }
  return result;
}

// max |A - N| / max(max |N|, max |A|, floor) per block; the largest over blocks.
inline double maxRelativeJacobianError(const std::vector<Eigen::MatrixXd>& analytic,
                                       const std::vector<Eigen::MatrixXd>& numeric,
                                       double floor = 1e-9) {
  if (analytic.size() != numeric.size() || analytic.empty()) return 1e300;
  double worst = 0.0;
  for (size_t k = 0; k < analytic.size(); ++k) {
    if (analytic[k].rows() != numeric[k].rows() || analytic[k].cols() != numeric[k].cols()) {
      return 1e300;
    }
    if (!analytic[k].allFinite() || !numeric[k].allFinite()) return 1e300;
    const double scale = std::max({analytic[k].cwiseAbs().maxCoeff(),
                                   numeric[k].cwiseAbs().maxCoeff(), floor});
    worst = std::max(worst, (analytic[k] - numeric[k]).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

}  // namespace testing_support
}  // namespace vins_estimator
