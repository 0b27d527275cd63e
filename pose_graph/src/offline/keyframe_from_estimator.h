// The estimator's keyframe (offline runner) as the pose graph's KeyframeInput, converted exactly
// as on the node path: through the keyframe_pose / keyframe_point messages the estimator node
// publishes (float32 points) and the pose graph node's message conversion.
#pragma once

#include <string>

#include "vins_estimator/offline/bag_runner.h"
#include "pose_graph/keyframe_data.h"

namespace pose_graph {
namespace offline {

// False (reason in `error`) for what the node would refuse too (non-finite values, bad image).
bool keyframeInputFromEstimator(const vins_estimator::offline::KeyframeWithImage& keyframe,
                                KeyframeInput* input, std::string* error);

}  // namespace offline
}  // namespace pose_graph
