// Layout of the optimization's parameter blocks and of the IMU error state, shared by the
// preintegration, the factors and the marginalization (the original's layout, so the estimator
// can hand the same double arrays to every factor).
#pragma once

namespace vins_estimator {

// Pose block: [p(3), q(4)] with q stored as Eigen's coeffs() order x, y, z, w.
constexpr int kPoseSize = 7;
constexpr int kPoseTangentSize = 6;  // [dp, dtheta], dtheta right-multiplied: q (x) Exp(dtheta)
// Speed-bias block: [v(3), b_a(3), b_g(3)].
constexpr int kSpeedBiasSize = 9;
constexpr int kInverseDepthSize = 1;
constexpr int kTimeOffsetSize = 1;

// Offsets in the 15-dim IMU error state / residual [dp, dtheta, dv, dba, dbg].
constexpr int kImuStateSize = 15;
constexpr int kOffsetP = 0;
constexpr int kOffsetR = 3;
constexpr int kOffsetV = 6;
constexpr int kOffsetBa = 9;
constexpr int kOffsetBg = 12;

}  // namespace vins_estimator
