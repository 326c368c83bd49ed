#pragma once
/// Obstacle-aware regions: the obstacle class split into vertical grids, each grid's nearest obstacle
/// (95th-percentile disparity of every obstacle component in it) turned into a trapezoid in the camera's
/// top-down X-Z plane (front edge at the obstacle, sides on the lines of sight, rear at z_f), dilated by
/// the safety margin; a waypoint through the free part of the far edge; and the per-bearing nearest
/// distances as the 72 five-degree sectors of MAVLink's OBSTACLE_DISTANCE.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "base/frame_sequence.hpp"
#include "ground/region_params.hpp"

namespace parallax::ground {

/// Four corners in the top-down plane, metres: x right, z forward.
struct Trapezoid {
    cv::Point2d frontLeft, frontRight, rearLeft, rearRight;
};

struct GridRegion {
    int u1 = 0, u2 = 0;    ///< columns [u1, u2) of the rectified image
    double zM = 0;         ///< nearest obstacle depth in the grid, z_f when none
    bool blocked = false;  ///< an obstacle nearer than z_f is in the grid
    /// Enough of the grid has a disparity to call it free when nothing blocks it (kMinSeenFraction); an unseen
    /// grid (the matcher's unmatched border, a blind spot) is unknown, never free.
    bool seen = true;
    /// Blocked where its ground, seen up to zM, goes on unmatched (regions.hidden_ground_blocks), not by an obstacle.
    bool groundHidden = false;
    Trapezoid area;        ///< from the obstacle to z_f along the grid's lines of sight
    Trapezoid margin;      ///< the same dilated by the safety margin
};

struct Waypoint {
    bool rotate = true;  ///< no free zone on the far edge: turn in place
    double xM = 0, zM = 0;
    std::string side;    ///< "ahead", "left", "right"; empty when rotating
};

/// Camera geometry of the rectified left view.
struct ViewGeometry {
    int width = 0;
    double focalPx = 0, baselineM = 0, cx = 0;
    double farthestM = 20;  ///< z_f
};

/// MAVLink OBSTACLE_DISTANCE layout: element i is the sector centred on bearing i * 5 deg, clockwise
/// from the vehicle's forward axis (so element 0 is straight ahead, 71 is 5 deg to the left); unknown
/// sectors (no overlap with the field of view, or only with unseen grids) are UINT16_MAX, seen but empty ones max + 1.
inline constexpr int kSectorCount = 72;
inline constexpr double kSectorDeg = 5.0;
inline constexpr std::uint16_t kSectorUnknown = 0xFFFF;
using SectorsCm = std::array<std::uint16_t, kSectorCount>;
/// OBSTACLE_DISTANCE max_distance for a farthest perception distance z_f: z_f in cm (UINT16_MAX stays "unknown").
inline std::uint16_t sectorMaxDistanceCm(double farthestM) {
    return static_cast<std::uint16_t>(std::min(65534.0, std::round(farthestM * 100.0)));
}

/// One blocked sector's distance in cm, saturated to [0, maxCm]: a NaN or negative range is 0 (touching).
std::uint16_t sectorDistanceCm(double metres, std::uint16_t maxCm);

/// Where the flight level is in this frame: the horizon row (where the ground's disparity reaches 0, from the road
/// profile or the ground plane) and the matching noise the heights allow for.
struct FlightLevel {
    double horizonRow = 0;  ///< in column horizonColumn
    double disparityNoisePx = 0;
    double groundSlope = 0;  ///< the road profile's s1 (px of disparity per row), 0 when only the horizon is known
    double horizonSlope = 0;   ///< rows per column: a rolled camera's horizon, -s2 / s1 of the road profile
    double horizonColumn = 0;  ///< the column horizonRow is in (the road profile's x0)
    double horizonAt(double column) const { return horizonRow + horizonSlope * (column - horizonColumn); }
};

/// A pixel at (row y, column x) with disparity d is (y_h(x) - y) B / d above the camera; it is above the flight level
/// when that height, with d raised by the matching noise (far points stay in), exceeds the clearance. A disparity or
/// baseline that is not a positive number is never above (never drop what cannot be placed).
inline bool aboveFlightLevel(const FlightLevel& level, double clearanceM, double baselineM, int row, int column, float disparity) {
    const double rise = (level.horizonAt(column) - row) * baselineM;  // height above the camera times d
    return rise > 0 && disparity > 0 && rise > clearanceM * (disparity + level.disparityNoisePx);
}

struct Regions {
    std::vector<GridRegion> grids;
    Waypoint waypoint;
    SectorsCm sectorsCm{};
    std::uint16_t maxDistanceCm = 0;  ///< z_f in cm; "nothing seen" sectors hold maxDistanceCm + 1
    double fovLeftDeg = 0, fovRightDeg = 0;  ///< bearings of the image's left and right edges
    std::string note;                        ///< why the grids are uneven, when they are
    std::optional<FlightLevel> flightLevel;  ///< the flight level regions.flight_band applied, when it applied one
    double clearanceAboveM = 0;              ///< with the clearance it applied
    int aboveFlightLevelPx = 0;              ///< obstacle pixels it left out
};

/// The flight level of a road profile d = s0 + s1 y: its horizon row is -s0 / s1. None when the profile has no
/// horizon (s1 not positive) or puts it more than 45 deg of pitch from the principal row cy (not a ground a flying
/// camera sees; heights from it would be wrong, and wrong on the unsafe side as often as not).
/// With a roll term (the profile's s2, from column x0) the horizon tilts: -s2 / s1 rows per column.
std::optional<FlightLevel> flightLevelOf(double s0, double s1, double cy, double focalPx, double disparityNoisePx, double s2 = 0,
                                         double x0 = 0);
/// The same for a horizon row already known (a fitted ground plane's).
std::optional<FlightLevel> flightLevelAt(double horizonRow, double cy, double focalPx, double disparityNoisePx);

/// Grid column ranges: width / grids each; when grids does not divide width the image counts as padded on
/// the right to the next multiple, so every grid has the same nominal width and the last is cut short.
std::vector<std::pair<int, int>> gridColumns(int width, int grids);

/// Builds the regions from the class map (kObstacle pixels) and the disparity (px, float) they came from.
/// spreadPx: how far the matcher's window spreads a near object's disparity sideways over the background;
/// the obstacle class is eroded by it horizontally first, so a near object does not claim its neighbour grid.
/// valid (CV_8U, non-zero = the disparity is valid), when given, decides which grids are seen.
/// level, when given and regions.flight_band is on: obstacle pixels above the flight level are left out first.
/// gray (the rectified left view, one channel, 8 or 16 bits), when given, tells a thin object the erosion would erase
/// (a pole: an edge in the image) from a speck (plain image); without a usable image such a component is kept.
Regions buildRegions(const cv::Mat& classes, const cv::Mat& disparity, const ViewGeometry& view, const RegionParams& params,
                     int spreadPx = 0, const cv::Mat& valid = {}, const std::optional<FlightLevel>& level = {},
                     const cv::Mat& gray = {});

/// Trapezoids, margins, waypoint and sectors of grids whose u1, u2, zM, blocked and seen are set.
void completeRegions(Regions& regions, const ViewGeometry& view, const RegionParams& params);

/// k-of-n confirmation of blocked grids over frames (sectors.confirm_frames of sectors.confirm_window): a grid
/// is blocked once blocked in k of the last n frames, at the nearest of their distances, and stays so while it
/// is; a grid blocked now but not confirmed yet is unseen (unknown, never free). The history is of one scene: a
/// seek or loop back (an index not after the last), a gap of over kMaxGapS or a changed grid layout starts it
/// again; frames a live source dropped do not (the drone's history must survive a slow frame); the same frame
/// again (the desk app re-runs a paused frame after a parameter change) replaces its entry.
class GridConfirmation {
public:
    /// Replaces each grid's blocked/zM by the confirmed ones and completes the regions again.
    void apply(Regions& regions, const ViewGeometry& view, const RegionParams& params, std::int64_t frameIndex, double timestampS);

private:
    struct Seen {
        bool blocked;
        double zM;
    };
    std::vector<std::vector<Seen>> m_history;  ///< per frame, newest last; per grid
    std::vector<std::pair<int, int>> m_columns;
    FrameSequence m_sequence;
};

/// Share of a grid's pixels with a valid disparity below which it counts as unseen.
inline constexpr double kMinSeenFraction = 0.2;

/// The shortest bypass of the margin regions towards the target through the free part of the far edge.
Waypoint chooseWaypoint(const std::vector<GridRegion>& grids, const ViewGeometry& view, const RegionParams& params);

/// Per-sector nearest distance of the grids' obstacles (raw depth, no margin), in cm, rotated by the mounting yaw.
SectorsCm toSectors(const std::vector<GridRegion>& grids, const ViewGeometry& view, double mountYawDeg);

/// Sectors measured from a camera at (forwardM, rightM) of the vehicle's centre, as seen from the centre: each blocked
/// sector's range is placed at its bearing and both edges from the camera, moved by the offset and binned again by
/// bearing from the centre at the nearest range; a blocked sector also keeps its own (moved) range, so no obstacle is
/// lost to a bin boundary. Free and unknown sectors keep their state (at z_f an offset of decimetres turns a bearing
/// by a fraction of a degree). The identity for a camera at the centre.
SectorsCm fromVehicleCentre(const SectorsCm& cameraSectors, std::uint16_t maxDistanceCm, double forwardM, double rightM);

}  // namespace parallax::ground
