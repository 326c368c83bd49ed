#pragma once
/// A second look at the ground the matcher left unmatched: each unmatched pixel below the horizon is matched once
/// more, against the fitted ground itself instead of a front-facing window.
#include <opencv2/core.hpp>

#include "ground/ground.hpp"

namespace parallax::ground {

/// What one rematch did.
struct Rematch {
    int tested = 0;    ///< unmatched pixels whose ground lay within the search and the image
    int accepted = 0;  ///< of those, matched on the ground now
    cv::Mat matched;   ///< CV_8U, 255 where a pixel was matched on the ground (empty when none was tested)
};

/// A matching window that faces the camera spans several pixels of disparity on a receding road (KITTI 000005's road
/// rises 0.3 px a row: 5.7 px over the census matcher's 19 rows), so the matcher leaves much of a plain road
/// unmatched, and its window cannot reach the bottom rows at all. This matches each unmatched pixel (`valid` 0) whose
/// ground disparity (the profile) is at least tOf once more, with the window sheared along the ground: every row of
/// the window compares the census strings of the two views at that row's own ground disparity, plus one offset for
/// the whole window (-6..+6 px; census 9x9 summed over 11x11, cut at the image's border). The pixel takes the
/// ground's disparity plus the best offset (with a parabola's subpixel step) when that offset is within 2 px, the
/// disparity lies in the road band (withinRoadBand: the sheared window holds for the ground only, so it never makes
/// an obstacle), and its cost is below ground.rematch_distinct % of every rival's: any offset 3 px or more away, and
/// any the road band leaves out. Plain surfaces (sky, a plain wall, plain road) match every offset alike and stay
/// unmatched, and so does whatever stands in front of the ground, which faces the camera and is not sheared. The
/// sheared window measures the ground and nothing else: the sphere path leaves these pixels out (Rematch::matched),
/// so an obstacle's extent is what the matcher measured.
Rematch rematchGround(const cv::Mat& leftGray, const cv::Mat& rightGray, const RoadProfile& profile, double tOf, int maxDisparity,
                      double baselineM, const GroundParams& params, cv::Mat& disparity, cv::Mat& valid);

}  // namespace parallax::ground
