// Files of the pose graph: the loop-corrected trajectory (vins_result_loop.csv, the original's
// format) and the saved map a later session reloads. A map is a folder (pose_graph/README.md,
// "Map files"):
//   pose_graph.txt        text: format version, the vocabulary and camera the map was built with,
//                         the place data's size and hash, every keyframe's poses, session and
//                         loop edge, and a checksum of all of it;
//   place_keyframes.bin   the place-recognition data (corners, BRIEF descriptors), when the map
//                         was built with loop closure.
#pragma once

#include <camera_model/camera.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "pose_graph/pose_graph.h"

namespace pose_graph {

class PoseGraphFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One line of vins_result_loop.csv: "t_ns,px,py,pz,qw,qx,qy,qz," (corrected pose, 5 decimals).
std::string formatLoopResultLine(const GraphKeyframe& keyframe);

// Rewrites `path` with one line per keyframe (through a temporary file renamed over `path`, so
// a reader never sees half a file). Throws PoseGraphFileError when it cannot be written.
void writeLoopResultCsv(const std::string& path, const std::vector<GraphKeyframe>& keyframes);

// What a map must agree with before a session may load it.
struct MapIdentity {
  static constexpr const char* kNone = "none";
  std::string vocabulary = kNone;  // describeVocabularyFile(); kNone without place data
  std::string camera = kNone;      // describeCamera(); kNone without a camera model
};

// "<file name> <bytes> <FNV-1a 64 hex>" of a vocabulary file. Throws PoseGraphFileError.
std::string describeVocabularyFile(const std::string& path);
// "<MODEL> <width> <height> u v ..." with the pixels (3 decimals) at which nine fixed rays
// project: the principal point first, then rays 20 and 35 deg off the axis, so the focal length,
// centre and distortion all enter.
std::string describeCamera(const camera_model::Camera& camera);

// Whether two describeCamera() texts name the same camera: model and size equal, every probe
// pixel within 0.01 px (MapIdentity::kNone only equals itself).
bool sameCamera(const std::string& a, const std::string& b);

struct PoseGraphMap {
  MapIdentity identity;
  std::vector<GraphKeyframe> keyframes;
  std::string place_data;  // the bytes of place_keyframes.bin; empty without place data
};

constexpr const char* kMapGraphFile = "pose_graph.txt";
constexpr const char* kMapPlaceFile = "place_keyframes.bin";

// Writes the map into `folder` (created when missing). Each file goes to a temporary file in the
// same folder, is fsync'ed and renamed over the old one, place data first, so a crash leaves the
// old map or a detectably mismatched pair, never a half-written file. Throws PoseGraphFileError.
void saveMap(const std::string& folder, const PoseGraphMap& map);

// Reads and checks a map folder: format tag and version, the checksum, every keyframe line, and
// that place_keyframes.bin is the one the graph file names (size and hash). Throws
// PoseGraphFileError naming the file and the reason.
PoseGraphMap loadMap(const std::string& folder);

// Throws PoseGraphFileError (naming `folder`) when a session with `session` may not load `map`:
// another camera, or place data described with another vocabulary, or no place data while the
// session looks for loops. Place data is ignored (not checked) when the session has no vocabulary.
void checkMapIdentity(const PoseGraphMap& map, const MapIdentity& session,
                      const std::string& folder);

}  // namespace pose_graph
