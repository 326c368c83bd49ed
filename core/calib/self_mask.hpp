#pragma once
/// The vehicle's own parts in the cameras' view (an airframe, a propeller guard, landing gear), as polygons in each
/// camera's raw image (px). The right camera's matter most: a left pixel whose match lies behind them has no match, and
/// a matcher gives it a wrong one (EuRoC's MAV: its white shell fills the bottom of cam1's view, and the left camera's
/// floor there read 0.3-0.9 m below itself). The pipeline drops every disparity that sees the vehicle in either view
/// (stereo::rejectSelfOccluded). Read from a calibration file's `self_mask_left` / `self_mask_right`, or from a file of
/// its own (`--self-mask`), each a list of polygons written as flat x, y lists:
///     self_mask_right: [[0, 467, 752, 369, 752, 480, 0, 480]]
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "base/status.hpp"

namespace parallax::calib {

using Polygon = std::vector<cv::Point2f>;

enum class CameraView { Left, Right };
inline constexpr CameraView kCameraViews[] = {CameraView::Left, CameraView::Right};

struct SelfMask {
    std::vector<Polygon> left, right;  ///< raw image px of cam0 / cam1
    std::string origin;                ///< the file it was read from, for messages (not part of its value)
    cv::Size drawnFor;                 ///< image_width x image_height when the file gives them; empty: any size
    bool empty() const { return left.empty() && right.empty(); }
    bool operator==(const SelfMask& o) const { return left == o.left && right == o.right; }
    std::vector<Polygon>& of(CameraView view) { return view == CameraView::Left ? left : right; }
    const std::vector<Polygon>& of(CameraView view) const { return view == CameraView::Left ? left : right; }
};

const char* selfMaskKey(CameraView view);  ///< "self_mask_left", "self_mask_right"
/// A mask over more of a view than this is a calibration warning (`run` prints it, `export` and `fly` refuse it).
inline constexpr double kSelfMaskWarningShare = 0.5;

/// Polygons from their flat x, y lists; `where` names the file and key in the errors (an odd count, fewer than three
/// points, a value that is not a finite number).
Result<std::vector<Polygon>> polygonsFrom(const std::vector<std::vector<double>>& flat, const std::string& where);
/// Every point within the image (0..width, 0..height): a polygon drawn for another camera is refused, not clipped.
Status checkSelfMask(const SelfMask& mask, cv::Size imageSize, const std::string& origin);
/// A YAML file holding self_mask_left and/or self_mask_right (at least one), and optionally image_width and
/// image_height: the size the polygons were drawn for (then checkSelfMask refuses a camera of another size).
Result<SelfMask> loadSelfMask(const std::string& path);
/// The mask as a file loadSelfMask reads back to the same polygons (coordinates to 1/100 px; image_width and
/// image_height from `drawnFor` when given; a view without polygons has no key). `comment` heads it as # lines.
std::string formatSelfMask(const SelfMask& mask, const std::string& comment = {});
/// formatSelfMask, written atomically (a failed write leaves the old file). A mask without polygons is refused: no
/// file could be read back from it.
Status saveSelfMask(const std::string& path, const SelfMask& mask, const std::string& comment = {});
/// CV_8U, 255 inside the polygons (their outlines included), 0 elsewhere.
cv::Mat rasterise(const std::vector<Polygon>& polygons, cv::Size size);
/// Share of the image's pixels inside the polygons (for `info`).
double coveredShare(const std::vector<Polygon>& polygons, cv::Size size);
/// "self mask FILE: left 1 polygon(s), 0.7 % of the raw view; right 1 polygon(s), 9.9 %" (run, export, the bundle's
/// summary, the desk app).
std::string describeSelfMask(const SelfMask& mask, cv::Size size);

}  // namespace parallax::calib
