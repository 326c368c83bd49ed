#pragma once
/// FrameResult: everything the pipeline produced for one frame, as plain data. Shared read-only
/// between the engine, the CLI writers and the GUI once published.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>

#include <optional>

#include "filter/filters.hpp"
#include "ground/ground.hpp"
#include "ground/ground_rematch.hpp"
#include "ground/regions.hpp"
#include "obstacle/obstacles.hpp"
#include "stereo/disparity.hpp"

namespace parallax::pipeline {

/// The stages a frame's time is reported for, in the order they run.
enum class Stage { Rectify, Grey, Match, Filter, Reproject, VDisparity, RoadProfile, Classify, Regions, Detect };
/// As `run --stats`, `bench --pipeline` and the Performance view print it.
inline const char* name(Stage stage) {
    switch (stage) {
        case Stage::Rectify: return "rectify";
        case Stage::Grey: return "grey";
        case Stage::Match: return "match";
        case Stage::Filter: return "filter";
        case Stage::Reproject: return "reproject";
        case Stage::VDisparity: return "vdisparity";
        case Stage::RoadProfile: return "road_profile";
        case Stage::Classify: return "classify";
        case Stage::Regions: return "regions";
        case Stage::Detect: return "detect";
    }
    return "?";
}

struct StageTime {
    Stage stage = Stage::Rectify;
    double ms = 0;
};

/// Which matcher matched the frame: the only one, or with mode switching (mode.enabled) the slow or the fast one.
enum class MatcherMode { Fixed, Slow, Fast };
/// As obstacles.jsonl writes it: "fixed", "slow", "fast".
inline const char* name(MatcherMode mode) {
    switch (mode) {
        case MatcherMode::Fixed: return "fixed";
        case MatcherMode::Slow: return "slow";
        case MatcherMode::Fast: return "fast";
    }
    return "?";
}

/// Why a sensor input was refused (counted per reason over a run; each frame also lists its own in words).
enum class InputRejection { SpeedNotFinite, SpeedOutOfRange, RangeNotPositive, RangeFromTheFuture, RangeUnknownSensor };
inline const char* name(InputRejection reason) {
    switch (reason) {
        case InputRejection::SpeedNotFinite: return "speed is not a finite number";
        case InputRejection::SpeedOutOfRange: return "speed outside 0..threshold.max_speed_mps";
        case InputRejection::RangeNotPositive: return "range reading is not a positive distance";
        case InputRejection::RangeFromTheFuture: return "range reading is from the future";
        case InputRejection::RangeUnknownSensor: return "range reading from a sensor culling does not know";
    }
    return "?";
}
/// What a run counts refused inputs by: the reason and, for a range reading, its sensor's id.
struct RejectedInput {
    InputRejection reason = InputRejection::SpeedNotFinite;
    std::string sensor;  ///< empty for the speed
    auto operator<=>(const RejectedInput&) const = default;
};
/// As run and fly print it in their summaries: "ultrasonic: range reading is not a positive distance".
inline std::string describe(const RejectedInput& r) { return r.sensor.empty() ? name(r.reason) : r.sensor + ": " + name(r.reason); }

struct FrameResult {
    std::int64_t index = 0;
    double timestampS = 0;
    std::int64_t captureNs = 0;  ///< StereoFrame::captureNs: when the light was captured (steady clock); 0 = not known
    std::uint64_t configGeneration = 0;  ///< which config snapshot produced it
    cv::Mat rectifiedLeft, rectifiedRight;  ///< as the source delivered them, rectified
    cv::Mat selfMaskLeft, selfMaskRight;    ///< the calibration's self mask in the rectified views (shared, not copied); empty: none
    cv::Mat leftGray, rightGray;            ///< inputs of the matcher: grey, 8 or 16 bit
    stereo::DisparityMap rawDisparity;  ///< as the matcher gave it
    stereo::DisparityMap disparity;     ///< after guided filter, opening and range culling
    cv::Mat points;                     ///< CV_32FC3, m, camera frame
    cv::Mat depth;                      ///< CV_32FC1, Euclidean distance in m, +inf where invalid
    cv::Mat obstacleMask;               ///< CV_8U, 255 = nearer than the look-ahead distance
    cv::Mat labels;                     ///< CV_32S connected components of the mask
    std::vector<obstacle::Obstacle> obstacles;
    cv::Mat vDisparity;                          ///< CV_32S, rows x (max disparity + 1); empty when the ground path is off
    std::optional<ground::RoadProfile> roadProfile;  ///< disparity = s1 * row + s0 + s2 * (column - x0); nullopt when none was found
    ground::Rematch groundRematch;                   ///< unmatched ground matched once more (ground.rematch)
    cv::Mat classes;                             ///< CV_8U: 0 free, 1 road, 2 obstacle (ground path only)
    std::optional<ground::Regions> regions;      ///< obstacle-aware regions, waypoint, 72 sectors (ground path only)
    double speedMps = 0;                ///< used for the threshold (telemetry or manual)
    bool speedFromTelemetry = false;
    double lookaheadM = 0;
    std::vector<filter::CullReport> culling;
    std::vector<std::string> inputRejections;  ///< sensor inputs refused this frame, with the reason
    MatcherMode matcherMode = MatcherMode::Fixed;
    std::vector<StageTime> stageTimes;
    double totalMs = 0;    ///< sum of the stage times (processing only)
    double latencyMs = 0;  ///< capture (captureNs) to result, when run by an engine
    std::string matcherName;
    double focalPx = 0;    ///< rectified focal length, for depth = focalPx * baselineM / disparity
    double baselineM = 0;
    cv::Point2d principalPx;  ///< rectified principal point (c_x, c_y)
};

using FrameResultPtr = std::shared_ptr<const FrameResult>;

}  // namespace parallax::pipeline
