#pragma once
/// The ground-aware path: V-disparity, road profile (a vote of each row's densest disparities, or the design's
/// Canny + leftmost edges + Hough; refined on the disparities near the line), and the class map by height above
/// the fitted ground or by the design's fuzzy road-ness lookup table.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "ground/ground_params.hpp"

namespace parallax::ground {

/// Row histogram of integer disparities: rows = image rows, columns = disparity 0..maxDisparity (CV_32S).
cv::Mat vDisparity(const cv::Mat& disparity, const cv::Mat& valid, int maxDisparity);
/// Column histogram (for display): rows = disparity 0..maxDisparity, columns = image columns.
cv::Mat uDisparity(const cv::Mat& disparity, const cv::Mat& valid, int maxDisparity);

/// The ground in disparity space: disparity = s1 * row + s0 + s2 * (column - x0). s1 * row + s0 is the line in
/// V-disparity of column x0 (with the roll fitted, s0 is the plane's, not the V-disparity fit's); s2 is the roll
/// term (a camera rolled by phi tilts the ground's disparity across each row, s2 about -s1 tan phi), 0 where it was
/// not fitted (ground.fit_roll) or the camera is level; x0 the column it is measured from (the image's middle).
struct RoadProfile {
    double s1 = 0, s0 = 0;
    double s2 = 0, x0 = 0;
    /// The ground's disparity at (row, column).
    double at(double row, double column) const { return s1 * row + s0 + s2 * (column - x0); }
};

/// Finds the road profile (ground.profile_fit); nullopt when no line with slope above minSlope has enough support.
/// With the baseline known, a line flatter than B / ground.max_camera_height_m is not the ground either (it would put
/// the camera higher than that: a facade's or a row of trees' band).
std::optional<RoadProfile> fitRoadProfile(const cv::Mat& vdisp, const cv::Mat& disparity, const cv::Mat& valid, const GroundParams& p,
                                          double baselineM = 0);
/// The flattest slope (px/row) a road profile may have: T_s, or B / ground.max_camera_height_m when steeper.
double flattestGroundSlope(const GroundParams& p, double baselineM);

/// Road-ness g in [0, 1] for a1 = 0..a1Count-1 px from the profile, sampled every 1/kA1Steps px (narrow
/// baselines have ground lines that rise by a fraction of a pixel per row), and a2 = 0..height-1 rows
/// above the bottom, by Mamdani inference: min for AND, max aggregation, centre of gravity.
class FuzzyRoadTable {
public:
    static constexpr int kA1Steps = 4;
    /// Rebuilds only when the parameters or the size change.
    void build(const FuzzyParams& params, int a1Count, int height);
    /// a1 in px (any value; beyond the table it is the last column), a2 in rows.
    double g(double a1, int a2) const {
        const int i = std::min(m_table.cols - 1, static_cast<int>(std::lround(a1 * kA1Steps)));
        return m_table.at<float>(a2, i);
    }
    const cv::Mat& table() const { return m_table; }  ///< CV_32F, rows a2, columns a1

    /// Membership of value a in set k (0-based) of K sets with critical points spaced evenly on [0, max].
    static double membership(double a, int k, int sets, double max);
    /// The inference for one input pair (what the table holds).
    static double infer(double a1, double a2, int sets, double a1Max, double a2Max);

private:
    cv::Mat m_table;
    FuzzyParams m_params;
    int m_height = -1;
};

enum Class : std::uint8_t { kFree = 0, kRoad = 1, kObstacle = 2 };

/// Class per pixel: free when the disparity is below T_of = f B / z_f (or invalid), road when g > T_road, else obstacle.
cv::Mat classify(const cv::Mat& disparity, const cv::Mat& valid, const std::optional<RoadProfile>& profile, const FuzzyRoadTable& table,
                 const FuzzyParams& fuzzy, double tOf);

/// Class per pixel by height above the fitted ground (ground.judge = height): free when the disparity is below
/// T_of = f B / z_f (or invalid), road when its height is within ground.road_height_m above and ground.road_below_m
/// below the ground, each widened by the height a disparity error of ground.disparity_noise_px makes at that depth,
/// else obstacle; with no profile every seen pixel is obstacle. An obstacle's lowest part, which the band calls road,
/// is obstacle again down to its foot; `leftGray` (the matcher's left input, optional) shows where the foot meets
/// the ground, so that the ground the matching window carried the obstacle's disparity onto stays road.
cv::Mat classifyByHeight(const cv::Mat& disparity, const cv::Mat& valid, const std::optional<RoadProfile>& profile,
                         double baselineM, double tOf, const GroundParams& p, const cv::Mat& leftGray = {});

/// Height in metres of the point seen at (row, column, disparity) above the ground the profile describes (negative:
/// below); NaN for a disparity that is not positive or a profile that does not rise.
double heightAboveGround(const RoadProfile& profile, double row, double column, double disparity, double baselineM);
/// Whether that point lies within classifyByHeight's road band (the same rule, per point); false where its height
/// cannot be computed.
bool withinRoadBand(const RoadProfile& profile, double row, double column, double disparity, double baselineM,
                    const GroundParams& p);

}  // namespace parallax::ground
