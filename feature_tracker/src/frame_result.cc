#include "feature_tracker/frame_result.h"

namespace feature_tracker {

const char* frameStatusName(FrameStatus status) {
  switch (status) {
    case FrameStatus::kPublished: return "published";
    case FrameStatus::kTrackedOnly: return "tracked only";
    case FrameStatus::kSkipped: return "skipped (slow motion)";
    case FrameStatus::kFirstFrame: return "first frame";
    case FrameStatus::kRejectedEmpty: return "rejected: empty image";
    case FrameStatus::kRejectedWrongSize: return "rejected: wrong image size";
    case FrameStatus::kRejectedWrongType: return "rejected: not an 8-bit grey image";
    case FrameStatus::kRejectedBadTimestamp: return "rejected: bad time stamp";
    case FrameStatus::kRejectedRepeatedTimestamp: return "rejected: repeated time stamp";
    case FrameStatus::kRejectedOutOfOrder: return "rejected: out-of-order time stamp";
  }
  return "unknown";
}

bool isRejected(FrameStatus status) {
  switch (status) {
    case FrameStatus::kPublished:
    case FrameStatus::kTrackedOnly:
    case FrameStatus::kSkipped:
    case FrameStatus::kFirstFrame:
      return false;
    default:
      return true;
  }
}

bool isPublished(FrameStatus status) {
  return status == FrameStatus::kPublished || status == FrameStatus::kFirstFrame;
}

}  // namespace feature_tracker
