#pragma once
/// Obstacle-level scores against ground truth (`parallax-cli score`): which true obstacles a frame had to find,
/// which detections found them, how far off their centres and radii were, how late the first detection came, and how
/// the 72 sectors sent to the flight controller compare with those the ground-truth disparity gives.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include <opencv2/core/matx.hpp>

#include "base/percentiles.hpp"

namespace parallax::eval {

/// A true obstacle of one frame (a sim clip's ground_truth.jsonl line), camera frame, metres.
struct TrueObstacle {
    int id = 0;
    cv::Vec3d centerM;
    double radiusM = 0;   ///< bounding sphere
    double farthestM = 0; ///< farthest visible point
    bool seenWhole = false;  ///< visible, not cut by the image border, wide enough to be matched (>= kMinWidthPx)
};
inline constexpr int kMinWidthPx = 20;

struct Detection {
    cv::Vec3d centerM;
    double radiusM = 0;
};

/// One frame's matching. A detection matches a true obstacle when their spheres overlap (centre distance at most
/// the sum of the radii); pairs are taken nearest first, one to one. A detection overlapping no true obstacle at all
/// is false; one overlapping an obstacle already taken (a fragment) is neither found nor false.
struct FrameMatch {
    int toFind = 0;           ///< true obstacles seen whole and entirely inside the look-ahead
    int found = 0;            ///< of those, matched
    int detections = 0;
    int falseDetections = 0;
    std::vector<int> toFindIds, foundIds;
    std::vector<double> centreErrorShare;  ///< |centre error| / range of the true centre, per found obstacle
    std::vector<double> radiusErrorShare;  ///< |radius error| / range, per found obstacle
};
FrameMatch matchFrame(const std::vector<TrueObstacle>& truth, const std::vector<Detection>& detections, double lookaheadM);

/// Time to first detection: per true obstacle, from the first frame it had to be found to the first frame it was.
class FirstDetections {
public:
    void add(const FrameMatch& m, double timestampS);
    /// Delays (s) of the obstacles found, and how many that had to be found never were.
    Percentiles delaysS() const;
    int neverFound() const;

private:
    std::map<int, double> m_enteredS, m_foundS;
};

/// The sectors from the matcher's disparity against those from the ground truth's, over the sectors the field of
/// view covers (the truth's known ones). Free counts as max_distance.
struct SectorComparison {
    Percentiles errorM;          ///< |distance difference| where either reports an obstacle (m)
    int covered = 0;             ///< sector readings compared
    int truthBlocked = 0;        ///< of those, an obstacle in the truth
    int missed = 0;              ///< the truth is blocked, the matcher says free or unknown (ArduPilot and PX4 ignore
                                 ///< unknown): the misses that crash a drone
    int unknown = 0;             ///< the truth is known, the matcher says unknown
    void add(const std::array<std::uint16_t, 72>& matcherCm, const std::array<std::uint16_t, 72>& truthCm, std::uint16_t maxDistanceCm);
    double missedShare() const { return truthBlocked > 0 ? static_cast<double>(missed) / truthBlocked : 0.0; }
};

}  // namespace parallax::eval
