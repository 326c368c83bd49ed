#pragma once
/// Obstacle truth derived from a scene's ground-truth disparity (KITTI's LiDAR, a rendered clip's exact depth): the
/// ground plane fitted robustly to the truth's 3D points, every truth pixel classed road (within a height band of
/// that plane) or obstacle (above it, nearer than z_f), and the 72 sectors computed from those classes by the same
/// code the pipeline uses (ground::buildRegions). Then the pipeline's classes and sectors are scored against them.
#include <opencv2/core/mat.hpp>

#include "base/status.hpp"
#include "ground/region_params.hpp"
#include "ground/regions.hpp"

namespace parallax::eval {

/// height(p) = normal . p + offset, metres above the plane; normal is unit and points up (camera y points down, so
/// its y is negative), offset is the camera's height above the ground.
struct GroundPlane {
    cv::Vec3d normal{0, -1, 0};
    double offset = 0;
    double heightOf(const cv::Vec3d& p) const { return normal.dot(p) + offset; }
};

struct TruthParams {
    double roadBandM = 0.25;     ///< |height| within this: road (as ground.road_height_m)
    double farthestM = 20;       ///< z_f: truth beyond it is free, as for the pipeline
    double inlierM = 0.10;       ///< RANSAC: a point within this of a candidate plane supports it
    double maxTiltDeg = 30;      ///< the ground's normal is within this of the camera's up axis
    int iterations = 400;
    unsigned seed = 1;           ///< the fit is deterministic for a seed
};

struct DerivedTruth {
    GroundPlane plane;
    int planeInliers = 0;
    cv::Mat classes;  ///< CV_8U: ground::kRoad, kObstacle, kFree (beyond z_f); kNoTruth where the truth has no disparity
    ground::Regions regions;  ///< from the truth's classes and disparity: the sectors a perfect pipeline would send
};
inline constexpr std::uint8_t kNoTruth = 255;

/// The fit on the truth's points nearer than z_f (disparity CV_32F, px, non-finite or <= 0 = unknown); an error when
/// fewer than 50 points or no plane within maxTiltDeg of level is found. knownClasses (CV_8U, ground::kRoad and
/// kObstacle, e.g. a rendered clip's classes/NNNNNN.png), when given, replaces the height test: a kerb or a pavement
/// is ground there although it stands above the plane; the plane is still fitted, to the pixels they call ground
/// (it gives the camera height).
Result<DerivedTruth> deriveTruth(const cv::Mat& disparity, const ground::ViewGeometry& view, double cy, const TruthParams& params,
                                 const ground::RegionParams& regionParams, const cv::Mat& knownClasses = {});

/// The pipeline's classes against the truth's, over the pixels the truth classes road or obstacle.
struct ClassScores {
    double groundRecall = 0, groundPrecision = 0;      ///< of truth road pixels classed road; of those classed road, truly road
    double obstacleRecall = 0, obstaclePrecision = 0;  ///< the same for obstacle
    int truthRoad = 0, truthObstacle = 0;
};
ClassScores scoreClasses(const cv::Mat& predicted, const cv::Mat& truth);

/// The sectors sent against the truth's, over the sectors the truth knows (blocked or free). Errors are |sent - truth|
/// in % of z_f (a free sector counts as z_f); a sector sent unknown is not an error (no data is never "free") but is
/// counted. freeWhereBlocked: of the truth's blocked sectors, the share sent free: the error that lets a drone fly
/// into something.
struct SectorError {
    double medianPct = 0, p95Pct = 0;
    double freeWhereBlocked = 0;
    int compared = 0, truthBlocked = 0, sentUnknown = 0;
};
SectorError sectorError(const ground::SectorsCm& sent, const ground::SectorsCm& truth, std::uint16_t maxDistanceCm);

}  // namespace parallax::eval
