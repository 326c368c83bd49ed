#pragma once
/// Disparity filters of the collision path. All work on float disparity in px plus a validity mask
/// (CV_8U, 255 = valid); invalid pixels never contribute to valid ones.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "filter/filter_params.hpp"

namespace parallax::filter {

/// Guided filter (He et al.) weighted by validity: pass 1 computes the per-window linear coefficients
/// A and B from weighted box sums, pass 2 averages A and B over the windows and applies q = A I + B.
/// guide: CV_8UC1 or CV_16UC1 (scaled to 0..1). Only valid pixels holding a finite value take part and are written (the
/// others keep their bits); O(1) per pixel in r. One pass over the image in Highway (guided_filter_hwy.cpp).
void guidedFilter(const cv::Mat& guide, cv::Mat& disparity, const cv::Mat& valid, int radius, double epsilon);

/// Opening (erosion then dilation, same element) of the disparity in place through scratch buffers. The erosion
/// is the minimum over the element's valid pixels where at least minValidShare of its pixels are valid, and 0 (far)
/// elsewhere; outside the image counts as far (0), so an element reaching past the edge erodes to 0, as before the
/// share existed. The dilation spreads no invalid pixel. Invalid pixels stay invalid.
void openDisparity(cv::Mat& disparity, const cv::Mat& valid, int size, KernelShape shape, double minValidShare, cv::Mat& scratch,
                   cv::Mat& count);

/// The range sensors culling knows the geometry of (cull.ultrasonic_*, cull.tof_*).
enum class RangeSensor { Ultrasonic, Tof };
/// The id files and links use: "ultrasonic", "tof".
const char* name(RangeSensor sensor);
/// The sensor an id names; nullopt for an id culling does not know (reported, never used).
std::optional<RangeSensor> rangeSensorOf(std::string_view id);

/// One range reading as seen at the frame's time.
struct RangeReading {
    std::string sensor;  ///< its id as recorded or received: name(RangeSensor) for a known one
    double distanceM = 0;
    double ageS = 0;  ///< frame time minus reading time
};

/// What culling did with one reading.
enum class CullStatus {
    Applied,
    Stale,             ///< older than cull.max_age_s
    NothingInRange,    ///< at or beyond the sensor's range: it saw nothing
    RejectedNotPositive,
    RejectedFromTheFuture,
    RejectedUnknownSensor,
};
/// As obstacles.jsonl writes it: "applied", "stale", "nothing in range", "rejected: <why>".
const char* name(CullStatus status);
/// A rejected reading is a bad input (counted), unlike a stale one or one that saw nothing.
bool isRejected(CullStatus status);

/// What culling did with each reading of one frame.
struct CullReport {
    std::string sensor;
    double distanceM = 0;
    CullStatus status = CullStatus::Applied;
    int culled = 0;  ///< pixels invalidated
};

/// Why a reading cannot be used at all (nullopt when it can): its distance is not a positive number, it is from
/// the future, or it is older than maxAgeS. Culling reports the reason; the matcher mode ignores such readings.
std::optional<CullStatus> readingProblem(const RangeReading& reading, double maxAgeS);

/// The pixels a cone about `axis` (unit, camera frame) with that half-angle can cover, as a rectangle of the image: the
/// bounding box of its footprint, with a pixel's margin; the whole image when the cone reaches the image plane's
/// horizon, or is 180 deg or wider. Culling tests only these pixels (at 640x480 and f = 320 px the ToF's 25 deg cone
/// visits under 7 % of them).
cv::Rect coneFootprint(const cv::Vec3d& axis, double halfAngleRad, double focalPx, cv::Point2d principal, cv::Size size);

/// Invalidates valid pixels inside a sensor's cone whose distance (from disparity, f, B and the
/// principal point) is below the reading minus the tolerance. Stale, out-of-range or absurd readings
/// do nothing and say why.
std::vector<CullReport> cullWithRangeSensors(cv::Mat& disparity, cv::Mat& valid, const std::vector<RangeReading>& readings,
                                             const CullParams& params, double focalPx, double baselineM, cv::Point2d principal);

/// Matcher mode with hysteresis: fast (small window) at speed, slow (large window) when slow or near.
class ModeSelector {
public:
    enum class Mode { Slow, Fast };
    /// speed NaN = unknown (keeps the mode); nearestRangeM <= 0 or NaN = no reading.
    Mode update(const ModeParams& params, double speedMps, double nearestRangeM);
    Mode mode() const { return m_mode; }

private:
    Mode m_mode = Mode::Slow;
};

}  // namespace parallax::filter
