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
#include "ground/regions.hpp"
#include "obstacle/obstacles.hpp"
#include "stereo/disparity.hpp"

namespace parallax::pipeline {

struct StageTime {
    std::string stage;
    double ms = 0;
};

struct FrameResult {
    std::int64_t index = 0;
    double timestampS = 0;
    std::int64_t captureNs = 0;  ///< StereoFrame::captureNs: when the light was captured (steady clock); 0 = not known
    std::uint64_t configGeneration = 0;  ///< which config snapshot produced it
    cv::Mat rectifiedLeft, rectifiedRight;  ///< as the source delivered them, rectified
    cv::Mat leftGray, rightGray;            ///< inputs of the matcher: grey, 8 or 16 bit
    stereo::DisparityMap rawDisparity;  ///< as the matcher gave it
    stereo::DisparityMap disparity;     ///< after guided filter, opening and range culling
    cv::Mat points;                     ///< CV_32FC3, m, camera frame
    cv::Mat depth;                      ///< CV_32FC1, Euclidean distance in m, +inf where invalid
    cv::Mat obstacleMask;               ///< CV_8U, 255 = nearer than the look-ahead distance
    cv::Mat labels;                     ///< CV_32S connected components of the mask
    std::vector<obstacle::Obstacle> obstacles;
    cv::Mat vDisparity;                          ///< CV_32S, rows x (max disparity + 1); empty when the ground path is off
    std::optional<ground::RoadProfile> roadProfile;  ///< disparity = s1 * row + s0; nullopt when none was found
    cv::Mat classes;                             ///< CV_8U: 0 free, 1 road, 2 obstacle (ground path only)
    std::optional<ground::Regions> regions;      ///< obstacle-aware regions, waypoint, 72 sectors (ground path only)
    double speedMps = 0;                ///< used for the threshold (telemetry or manual)
    bool speedFromTelemetry = false;
    double lookaheadM = 0;
    std::vector<filter::CullReport> culling;
    std::vector<std::string> inputRejections;  ///< sensor inputs refused this frame, with the reason
    std::string matcherMode;            ///< "fixed", "fast" or "slow"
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
