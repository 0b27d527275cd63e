#include "vins_estimator/offline/bag_runner.h"

#include <cv_bridge/cv_bridge.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/image_encodings.h>
#include <std_msgs/Bool.h>
#include <sys/resource.h>

#include <chrono>
#include <exception>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <thread>

#include "vins_estimator/ros_io/message_conversion.h"
#include "offline/bounded_queue.h"
#include "vins_estimator/offline/command_line.h"
#include "vins_estimator/output/covariance_io.h"
#include "vins_estimator/simd.h"

namespace vins_estimator {
namespace offline {

namespace {

// The feature tracker node's restart requests (recorded in a bag, or injected by a test).
const char* const kRestartTopic = "/feature_tracker/restart";

constexpr size_t kWarningsShownPerKind = 5;
// Images kept for keyframes: the keyframe is 2 frames before the newest processed one, and a few
// frames may be queued for IMU coverage.
constexpr size_t kRecentImages = 15;

double cpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// The tracker's published features as the feature_tracker node would send them: through the
// feature message and back, so offline runs see the node's float32 rounding exactly.
bool toFeatureFrame(const std::vector<feature_tracker::Feature>& features, const ros::Time& stamp,
                    FeatureFrame* frame, std::string* error) {
  FeatureFrame full;
  full.timestamp = stamp.toSec();
  full.points.reserve(features.size());
  for (const feature_tracker::Feature& f : features) {
    FeaturePoint p;
    p.id = f.id;
    p.normalized = f.normalized;
    p.pixel = Eigen::Vector2d(f.pixel.x, f.pixel.y);
    p.velocity = f.velocity;
    full.points.push_back(p);
  }
  return ros_io::featureFrameFromCloud(ros_io::cloudFromFeatureFrame(full, stamp), frame, error);
}

}  // namespace

void BagRunner::openLog(const std::string& path, const std::string& what,
                        const std::string& header, LogFile* log) {
  log->reset(std::fopen(path.c_str(), "w"));
  if (!*log) throw std::runtime_error("cannot write the " + what + " log '" + path + "'");
  std::fprintf(log->get(), "%s\n", header.c_str());
}

BagRunner::BagRunner(const BagRunOptions& options) : options_(options) {
  estimator_params_ = loadEstimatorParams(options.config_file);
  estimator_params_.publish_covariance = !options.covariance_log.empty();
  if (!options.output_dir.empty()) {
    std::string dir = options.output_dir;
    if (dir.back() != '/') dir += '/';
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (!std::filesystem::is_directory(dir)) {
      throw std::runtime_error("cannot create the output folder '" + dir + "'");
    }
    estimator_params_.output_path = dir;
    estimator_params_.result_csv = dir + "vins_result_no_loop.csv";
    estimator_params_.extrinsic_csv = dir + "extrinsic_parameter.csv";
  }
  estimator_params_.use_solver_time_limit = options.wall_clock_solver_budget;
  if (options.vins_folder.empty()) {
    const VinsFolderChoice choice = chooseVinsFolder(options.config_file);
    std::fprintf(options_.log, "[vins_offline] vins_folder %s (%s)\n", choice.folder.c_str(),
                 choice.reason.c_str());
    options_.vins_folder = choice.folder;
  }
  // Results differ between the two builds by rounding (~0.1 mm): say which one this run is.
  std::fprintf(options_.log, "[vins_offline] solver kernels: %s\n", simd::kernelBuildName());
  std::fprintf(options_.log, "[vins_offline] %s\n",
               visualWeightingDescription(estimator_params_).c_str());
  tracker_params_ = feature_tracker::loadTrackerParams(options.config_file, options_.vins_folder);
  if (tracker_params_.fisheye) {
    std::fprintf(options_.log, "[vins_offline] %s\n", tracker_params_.fisheye_mask_origin.c_str());
  }
  tracker_ = std::make_unique<feature_tracker::FeatureTracker>(tracker_params_);
  if (!options.initialization_log.empty()) {
    openLog(options.initialization_log, "initialization",
            "# attempt,<bag s>,refused|accepted,<message>\n"
            "# window,<bag s>,<frame image stamp s>,px,py,pz,qw,qx,qy,qz,vx,vy,vz\n"
            "# alignment,<bag s>,<scale>,<scale relative std>,<whitened residual RMS>,"
            "<frames before the window>\n"
            "# candidate,<bag s>,<frame image stamp s>,px,py,pz",
            &initialization_log_);
  }
  if (!options.covariance_log.empty()) {
    openLog(options.covariance_log, "covariance", covarianceCsvHeader(), &covariance_log_);
  }
  loop_ = std::make_unique<EstimationLoop>(
      estimator_params_,
      [this](const ProcessedFrame& frame, const Estimator& estimator) { onFrame(frame, estimator); });
}

BagRunner::~BagRunner() = default;

void BagRunner::warn(const std::string& kind, const std::string& message) {
  std::lock_guard<std::mutex> lock(warnings_mutex_);
  const size_t count = ++warnings_[kind];
  if (count <= kWarningsShownPerKind) {
    std::fprintf(options_.log, "[vins_offline] warning: %s%s\n", message.c_str(),
                 count == kWarningsShownPerKind ? " (further ones of this kind not shown)" : "");
  }
}

void BagRunner::onFrame(const ProcessedFrame& frame, const Estimator& estimator) {
  estimator_ms_.push_back(frame.process_ms);
  if (frame.report.outcome == FrameOutcome::kTracking) {
    solve_ms_.push_back(frame.report.solve_ms);
    solver_iterations_.push_back(frame.report.solve.iterations);
  }
  if (options_.on_relocalization) {
    if (const std::optional<RelocalizationResult> result = estimator.relocalization()) {
      options_.on_relocalization(*result);
    }
  }
  if (options_.on_keyframe) {
    if (const std::optional<KeyframeOutput> keyframe = estimator.newKeyframe()) {
      handOutKeyframe(*keyframe, estimator);
    }
  }
  if (frame.report.outcome == FrameOutcome::kInitializing && !frame.report.message.empty()) {
    ++summary_.initialization_refusals;
  }
  if (initialization_log_) logInitialization(frame, estimator);
  if (!summary_.first_pose_at && estimator.hasPose()) {
    summary_.first_pose_at = frame.stamp - bag_start_;
  }
  if (covariance_log_ && estimator.hasPose()) {
    if (const std::optional<StateCovariance> covariance = estimator.latestCovariance()) {
      std::fprintf(covariance_log_.get(), "%s\n",
                   covarianceCsvLine(frame.stamp_ns, *covariance).c_str());
    }
  }
  if (!frame.report.solve.failure.empty()) {
    ++summary_.solve_failures;
    char stamp[64];
    std::snprintf(stamp, sizeof(stamp), "window solve failed at t = %.2f s: ",
                  frame.stamp - bag_start_);
    warn("solve failure", stamp + frame.report.solve.failure +
                              " (the window keeps its last good state)");
  }
  switch (frame.report.outcome) {
    case FrameOutcome::kInitialized:
      ++summary_.initializations;
      if (!summary_.initialized_at) summary_.initialized_at = frame.stamp - bag_start_;
      std::fprintf(options_.log, "[vins_offline] initialized at t = %.2f s: %s\n",
                   frame.stamp - bag_start_, frame.report.message.c_str());
      break;
    case FrameOutcome::kFailureReset:
      std::fprintf(options_.log, "[vins_offline] failure reset at t = %.2f s: %s\n",
                   frame.stamp - bag_start_, frame.report.message.c_str());
      break;
    case FrameOutcome::kTracking:
      if (!frame.report.message.empty()) {  // e.g. the bias walk adapted
        std::fprintf(options_.log, "[vins_offline] at t = %.2f s: %s\n",
                     frame.stamp - bag_start_, frame.report.message.c_str());
      }
      break;
    default:
      break;
  }
}

void BagRunner::logInitialization(const ProcessedFrame& frame, const Estimator& estimator) {
  const FrameReport& report = frame.report;
  const bool accepted = report.outcome == FrameOutcome::kInitialized;
  if (!accepted && (report.outcome != FrameOutcome::kInitializing || report.message.empty())) {
    return;
  }
  std::FILE* out = initialization_log_.get();
  std::fprintf(out, "attempt,%.3f,%s,%s\n", frame.stamp - bag_start_,
               accepted ? "accepted" : "refused", report.message.c_str());
  if (const std::optional<AlignmentCandidate>& a = estimator.lastAlignmentCandidate()) {
    std::fprintf(out, "alignment,%.3f,%.6f,%.6f,%.6f,%d\n", frame.stamp - bag_start_, a->scale,
                 a->scale_relative_std, a->residual_rms, a->frames_before_window);
    for (size_t k = 0; k < a->stamps.size(); ++k) {
      std::fprintf(out, "candidate,%.3f,%.9f,%.6f,%.6f,%.6f\n", frame.stamp - bag_start_,
                   a->stamps[k] - estimator.timeOffset(), a->positions[k].x(),
                   a->positions[k].y(), a->positions[k].z());
    }
  }
  if (!accepted) return;
  for (const BodyState& s : estimator.windowStates()) {
    const Eigen::Quaterniond q = s.orientation();
    std::fprintf(out, "window,%.3f,%.9f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,%.6f,%.6f,%.6f\n",
                 frame.stamp - bag_start_, s.timestamp - estimator.timeOffset(), s.p.x(), s.p.y(),
                 s.p.z(), q.w(), q.x(), q.y(), q.z(), s.v.x(), s.v.y(), s.v.z());
  }
}

void BagRunner::handOutKeyframe(const KeyframeOutput& keyframe, const Estimator& estimator) {
  // Stamped as the node stamps keyframe_pose: the state is on the IMU clock, the stamp the image's.
  const double image_time = keyframe.state.timestamp - estimator.timeOffset();
  KeyframeWithImage out;
  out.stamp_ns = loop_->stampNsOf(image_time);
  for (const auto& [stamp_ns, image] : recent_images_) {
    if (stamp_ns == out.stamp_ns) out.image = image->image;
  }
  if (out.image.empty()) {
    warn("keyframe image", "no image kept for the keyframe at " +
                               std::to_string(image_time - bag_start_) + " s; keyframe skipped");
    return;
  }
  out.keyframe = keyframe;
  out.R_bc = estimator.extrinsicRotation();
  out.t_bc = estimator.extrinsicTranslation();
  if (const std::optional<RelocalizationRequest> request = options_.on_keyframe(out)) {
    loop_->setRelocalization(*request);
  }
}

RunSummary BagRunner::run() {
  summary_ = RunSummary{};
  recent_images_.clear();
  estimator_ms_.clear();
  solve_ms_.clear();
  solver_iterations_.clear();
  std::vector<double> tracker_ms;
  wall_start_ = std::chrono::steady_clock::now();
  const double cpu_start = cpuSeconds();

  rosbag::Bag bag;
  try {
    bag.open(options_.bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot read the bag '" + options_.bag_path + "': " + e.what());
  }
  const std::string& image_topic = tracker_params_.image_topic;
  const std::string& imu_topic = estimator_params_.imu_topic;
  // The restart topic too: a recorded tracker restart request resets the estimator, as the node's.
  requireTopics(bag, {{"image_topic", image_topic}, {"imu_topic", imu_topic}});
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{image_topic, imu_topic,
                                                                      kRestartTopic}));
  bag_start_ = view.getBeginTime().toSec();
  summary_.bag_duration_s = (view.getEndTime() - view.getBeginTime()).toSec();
  next_progress_ = options_.progress_interval;

  if (options_.pipelined) {
    // Enough for a few frames' worth of IMU samples and frames: the tracker may run ahead.
    BoundedQueue<EstimatorInput> queue(256);
    std::exception_ptr estimator_error;
    std::thread estimator_thread([this, &queue, &estimator_error] {
      try {
        while (std::optional<EstimatorInput> input = queue.pop()) feedEstimator(*input);
      } catch (...) {
        estimator_error = std::current_exception();
        queue.close();  // the reading thread stops at its next push
      }
    });
    try {
      readAndTrack(view, [&queue](EstimatorInput&& input) { return queue.push(std::move(input)); },
                   &tracker_ms);
    } catch (...) {
      queue.close();
      estimator_thread.join();
      throw;
    }
    queue.close();
    estimator_thread.join();
    if (estimator_error) std::rethrow_exception(estimator_error);
  } else {
    readAndTrack(view, [this](EstimatorInput&& input) {
      feedEstimator(input);
      return true;
    }, &tracker_ms);
  }
  bag.close();

  summary_.frames_processed = loop_->framesProcessed();
  summary_.poses_written = loop_->posesWritten();
  summary_.failure_resets = loop_->failureResets();
  summary_.input_resets = loop_->inputResets();
  summary_.wall_s = millisecondsSince(wall_start_) / 1000.0;
  summary_.cpu_s = cpuSeconds() - cpu_start;
  summary_.tracker = summarizeTimes(tracker_ms);
  summary_.estimator = summarizeTimes(estimator_ms_);
  summary_.window_solve = summarizeTimes(solve_ms_);
  summary_.solver_iterations = summarizeTimes(solver_iterations_);
  summary_.final_td = loop_->estimator().timeOffset();
  if (loop_->writeFailures() > 0) {
    warn("write", std::to_string(loop_->writeFailures()) + " lines could not be written to " +
                      estimator_params_.result_csv);
  }
  return summary_;
}

void BagRunner::requireTopics(
    const rosbag::Bag& bag,
    const std::vector<std::pair<std::string, std::string>>& key_topics) const {
  std::map<std::string, std::pair<std::string, size_t>> contents;  // topic -> (type, messages)
  rosbag::View everything(bag);
  for (const rosbag::ConnectionInfo* connection : everything.getConnections()) {
    contents[connection->topic].first = connection->datatype;
  }
  for (auto& [topic, entry] : contents) {
    entry.second = rosbag::View(bag, rosbag::TopicQuery(topic)).size();
  }
  std::string missing;
  for (const auto& [key, topic] : key_topics) {
    const auto found = contents.find(topic);
    if (found == contents.end() || found->second.second == 0) {
      missing += (missing.empty() ? "" : ", ") + topic + " (" + key + ")";
    }
  }
  if (missing.empty()) return;
  std::string listing;
  for (const auto& [topic, entry] : contents) {
    listing += "\n  " + topic + "  " + entry.first + "  " + std::to_string(entry.second) +
               " messages";
  }
  throw std::runtime_error("the bag '" + options_.bag_path + "' has no messages on " + missing +
                           " of " + estimator_params_.config_file + "; it has:" +
                           (listing.empty() ? std::string(" no messages at all") : listing));
}

void BagRunner::readAndTrack(rosbag::View& view,
                             const std::function<bool(EstimatorInput&&)>& emit,
                             std::vector<double>* tracker_ms) {
  const std::string& imu_topic = estimator_params_.imu_topic;
  const std::string& image_topic = tracker_params_.image_topic;
  for (const rosbag::MessageInstance& message : view) {
    const double bag_time = message.getTime().toSec() - bag_start_;
    if (message.getTopic() == kRestartTopic) {
      const std_msgs::Bool::ConstPtr restart = message.instantiate<std_msgs::Bool>();
      if (!restart || !restart->data) continue;
      std::fprintf(options_.log, "[vins_offline] restart request in the bag at t = %.2f s\n",
                   bag_time);
      EstimatorInput input;
      input.kind = EstimatorInput::Kind::kRestart;
      input.bag_time = bag_time;
      if (!emit(std::move(input))) return;
      continue;
    }
    if (message.getTopic() == imu_topic) {
      const sensor_msgs::Imu::ConstPtr imu = message.instantiate<sensor_msgs::Imu>();
      if (!imu) {
        warn("imu type", imu_topic + " carries " + message.getDataType() + ", not sensor_msgs/Imu");
        continue;
      }
      ++summary_.imu_samples;
      EstimatorInput input;
      input.kind = EstimatorInput::Kind::kImu;
      input.bag_time = bag_time;
      input.imu = ros_io::imuSampleFromMsg(*imu);
      if (!emit(std::move(input))) return;
      continue;
    }

    const sensor_msgs::Image::ConstPtr image = message.instantiate<sensor_msgs::Image>();
    ++summary_.images;
    if (!image) {
      ++summary_.images_skipped;
      warn("image type", image_topic + " carries " + message.getDataType() +
                             ", not sensor_msgs/Image");
      continue;
    }
    cv_bridge::CvImageConstPtr grey;
    try {
      if (image->encoding == sensor_msgs::image_encodings::TYPE_8UC1) {
        // Grey already, but cv_bridge will not relabel 8UC1 as mono8 (the node does the same).
        grey = cv_bridge::toCvCopy(image);
      } else {
        grey = cv_bridge::toCvShare(image, sensor_msgs::image_encodings::MONO8);
      }
    } catch (const cv_bridge::Exception& e) {
      ++summary_.images_skipped;
      warn("image conversion", std::string("image conversion failed: ") + e.what());
      continue;
    }
    const auto tracker_start = std::chrono::steady_clock::now();
    const feature_tracker::FrameResult result =
        tracker_->processImage(grey->image, image->header.stamp.toSec());
    tracker_ms->push_back(millisecondsSince(tracker_start));
    if (result.tracks_reset) {
      std::fprintf(options_.log, "[vins_offline] t = %.2f s: %s\n", bag_time,
                   result.message.c_str());
    }
    if (result.restarted) {
      std::fprintf(options_.log, "[vins_offline] tracker restarted at t = %.2f s: %s\n", bag_time,
                   result.message.c_str());
      EstimatorInput input;
      input.kind = EstimatorInput::Kind::kRestart;
      input.bag_time = bag_time;
      if (!emit(std::move(input))) return;
    }
    if (feature_tracker::isRejected(result.status)) {
      ++summary_.images_skipped;
      warn("image rejected", "image at " + std::to_string(bag_time) + " s skipped: " +
                                 result.message);
      continue;
    }
    if (result.status == feature_tracker::FrameStatus::kSkipped) ++summary_.images_not_tracked;
    if (!feature_tracker::isPublished(result.status)) continue;
    ++summary_.feature_frames;
    EstimatorInput input;
    input.kind = EstimatorInput::Kind::kFrame;
    input.bag_time = bag_time;
    input.stamp_ns = ros_io::toNanoseconds(image->header.stamp);
    if (options_.on_keyframe) input.image = grey;
    std::string error;
    if (!toFeatureFrame(result.features, image->header.stamp, &input.frame, &error)) {
      warn("feature frame", "feature frame dropped: " + error);
      continue;
    }
    if (!emit(std::move(input))) return;
  }
}

void BagRunner::reportFramesBeforeImu(const InputOutcome& outcome, double bag_time) {
  if (outcome.frames_before_imu_dropped == 0) return;
  summary_.input_problems += outcome.frames_before_imu_dropped;
  warn("frame before imu", std::to_string(outcome.frames_before_imu_dropped) +
                               " feature frame(s) taken before the IMU's first sample dropped (at " +
                               std::to_string(bag_time) + " s)");
}

void BagRunner::feedEstimator(const EstimatorInput& input) {
  if (options_.progress_interval > 0.0 && input.bag_time >= next_progress_) {
    std::fprintf(options_.log, "[vins_offline] %.1f / %.1f s of bag, %zu frames, %s, %.1f s wall\n",
                 input.bag_time, summary_.bag_duration_s, loop_->framesProcessed(),
                 loop_->estimator().initialized() ? "initialized" : "not initialized",
                 millisecondsSince(wall_start_) / 1000.0);
    next_progress_ += options_.progress_interval;
  }
  switch (input.kind) {
    case EstimatorInput::Kind::kImu: {
      // The record time is the arrival time the node would see (clock-jump detection).
      const InputOutcome outcome = loop_->addImu(input.imu, bag_start_ + input.bag_time);
      if (outcome.clock_jump > 0.0) {
        std::fprintf(options_.log, "[vins_offline] clock jump of %.3f s at t = %.2f s: stamps "
                     "taken back\n", outcome.clock_jump, input.bag_time);
      }
      reportFramesBeforeImu(outcome, input.bag_time);
      if (outcome.spikes_dropped > 0) {
        ++summary_.input_problems;
        warn("imu spike", "IMU spike dropped near " + std::to_string(input.bag_time) + " s");
      }
      if (outcome.status != InputStatus::kAccepted) {
        ++summary_.input_problems;
        warn(std::string("imu ") + toString(outcome.status),
             "IMU sample at " + std::to_string(input.bag_time) + " s: " + toString(outcome.status));
      }
      break;
    }
    case EstimatorInput::Kind::kRestart:
      loop_->restart();
      break;
    case EstimatorInput::Kind::kFrame: {
      if (input.image) {
        recent_images_.emplace_back(input.stamp_ns, input.image);
        if (recent_images_.size() > kRecentImages) recent_images_.pop_front();
      }
      const InputOutcome outcome =
          loop_->addFrame(input.frame, input.stamp_ns, bag_start_ + input.bag_time);
      if (outcome.clock_jump > 0.0) {
        std::fprintf(options_.log, "[vins_offline] clock jump of %.3f s at t = %.2f s: stamps "
                     "taken back\n", outcome.clock_jump, input.bag_time);
      }
      reportFramesBeforeImu(outcome, input.bag_time);
      if (outcome.status != InputStatus::kAccepted) {
        ++summary_.input_problems;
        warn(std::string("frame ") + toString(outcome.status),
             "feature frame at " + std::to_string(input.bag_time) + " s: " +
                 toString(outcome.status));
      }
      break;
    }
  }
}

}  // namespace offline
}  // namespace vins_estimator
