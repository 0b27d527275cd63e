// One frame's state covariance as a CSV line, for the offline runner's --covariance-log and the
// consistency check against ground truth (support_files/scripts/measure_covariance_consistency.py):
// `t_ns,c_0_0,c_0_1,...,c_14_14` — the image stamp in integer nanoseconds, then the upper triangle
// of the 15 x 15 covariance row by row, in the error-state order of estimator.h's StateCovariance
// ([dp, dtheta, dv, dba, dbg]: dtheta in the body frame, right-multiplied; the rest in the world
// frame).
#pragma once

#include <cstdint>
#include <string>

#include "vins_estimator/estimator.h"

namespace vins_estimator {

std::string covarianceCsvHeader();
std::string covarianceCsvLine(int64_t image_stamp_ns, const StateCovariance& covariance);

}  // namespace vins_estimator
