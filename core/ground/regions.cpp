#include "ground/regions.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "base/grey_scale.hpp"
#include "ground/ground.hpp"

namespace parallax::ground {
namespace {

constexpr double kDegPerRad = 180.0 / CV_PI;

double bearingDeg(double u, const ViewGeometry& v) { return std::atan((u - v.cx) / v.focalPx) * kDegPerRad; }

/// Corners of the region behind a front edge from xLeft to xRight at depth z, bounded by the lines of sight.
Trapezoid alongRays(double xLeft, double xRight, double z, double zFar) {
    const double k = zFar / z;
    return {{xLeft, z}, {xRight, z}, {xLeft * k, zFar}, {xRight * k, zFar}};
}

/// 95th percentile of the values (reorders them).
float percentile95(std::vector<float>& values) {
    const auto k = static_cast<std::ptrdiff_t>(std::floor(0.95 * static_cast<double>(values.size() - 1)));
    std::nth_element(values.begin(), values.begin() + k, values.end());
    return values[static_cast<std::size_t>(k)];
}

/// Clears the obstacle pixels above the flight level; returns how many.
int clearAboveFlightLevel(cv::Mat& obstacles, const cv::Mat& disparity, double baselineM, const FlightLevel& level, double clearanceM) {
    int cleared = 0;
    const double highest = std::max(level.horizonAt(0), level.horizonAt(obstacles.cols - 1));  // the horizon's lowest row index
    for (int y = 0; y < obstacles.rows; ++y) {
        if (!(highest > y)) continue;  // at or below the horizon everywhere: at the flight level or under it
        std::uint8_t* o = obstacles.ptr<std::uint8_t>(y);
        const float* d = disparity.ptr<float>(y);
        for (int x = 0; x < obstacles.cols; ++x)
            if (o[x] && aboveFlightLevel(level, clearanceM, baselineM, y, x, d[x])) {
                o[x] = 0;
                ++cleared;
            }
    }
    return cleared;
}

/// Grey levels (of 255) a pixel's 3x3 neighbourhood must span in the left image for its disparity to show the view going
/// on past a hidden ground: a real camera's noise matched on a plain wall lands at any disparity, far ones included
/// (18-40 % of the rendered real-camera room's pixels above its floor's end), but shows no such contrast.
constexpr double kBeyondContrast = 16;
/// The share of a column's pixels between a hidden ground's row and the horizon that, matched farther than that
/// ground on contrast, show the view going on past it there: Karlsruhe's far road is too plain to match, but the cars
/// and facades beyond it match, often only in the rows near the horizon (at a fifth, 5 of its grids were blocked and
/// its waypoint turned right in 6 more frames).
constexpr double kBeyondShare = 0.1;
/// The share of the columns unmatched along the hidden ground's run that must be seen past for the run to hide
/// nothing: a plain pillar or door over part of the grid, with texture beside it, still blocks.
constexpr double kSeenPastColumns = 0.8;

/// Where the left image has kBeyondContrast in a 3x3 neighbourhood (255); empty without a usable image of `size`. A
/// 16-bit image counts in 255ths of 12 bits below 4096 and of 16 bits above: never of 10 bits, whose 4 times larger
/// levels would let a dark 12-bit frame's noise on a plain wall pass for contrast (the safe side of the guess).
cv::Mat contrastOf(const cv::Mat& gray, cv::Size size) {
    if (!usableGreyImage(gray, size)) return {};
    cv::Mat levels = gray;
    if (gray.depth() == CV_16U) gray.convertTo(levels, CV_8U, eightBitScaleOf(gray, 12));
    cv::Mat brightest, darkest;
    cv::dilate(levels, brightest, cv::Mat());
    cv::erode(levels, darkest, cv::Mat());
    return (brightest - darkest) >= kBeyondContrast;
}

/// The left image's contrastOf, computed at its first use in a frame: most frames have no hidden ground to judge.
class LazyContrast {
public:
    LazyContrast(const cv::Mat& gray, cv::Size size) : m_gray(gray), m_size(size) {}
    const cv::Mat& mask() {
        if (!m_mask) m_mask = contrastOf(m_gray, m_size);
        return *m_mask;
    }

private:
    const cv::Mat& m_gray;
    cv::Size m_size;
    std::optional<cv::Mat> m_mask;
};

/// Whether the view is seen past a hidden ground's run (rows runRow - kHiddenRows + 1 .. runRow): of the grid's
/// columns whose ground was seen below (`groundColumn`, from u1) and that the run found unmatched, at least kSeenPastColumns
/// hold, between runRow and the horizon (from the ground up to the camera's height at that depth), kBeyondShare of pixels matched
/// farther than that ground (by the larger of the disparity noise and 10 %) where the image has contrast. A plain wall hides all
/// that lies behind it. Without a usable image (`contrast` empty) nothing is seen past: the block stays.
bool seenBeyond(const cv::Mat& valid, const cv::Mat& disparity, const cv::Mat& contrast, const std::vector<char>& groundColumn,
                const FlightLevel& level, double hiddenDisparity, double horizon, int runRow, int runRows, int u1, int u2) {
    if (contrast.empty()) return false;
    const float farther = static_cast<float>(hiddenDisparity - std::max(level.disparityNoisePx, 0.1 * hiddenDisparity));
    const int top = static_cast<int>(std::max(0.0, std::ceil(horizon)));
    if (top > runRow) return false;
    int unmatchedColumns = 0, seenPast = 0;
    for (int x = u1; x < u2; ++x) {
        if (!groundColumn[static_cast<std::size_t>(x - u1)]) continue;  // its ground was never seen: it hides none
        int unmatched = 0;
        for (int y = runRow; y > runRow - runRows && y >= 0; --y) unmatched += !valid.at<std::uint8_t>(y, x);
        if (2 * unmatched <= runRows) continue;  // matched along the run: not where something might hide
        ++unmatchedColumns;
        int beyond = 0;
        for (int y = runRow; y >= top; --y) {
            const float d = disparity.at<float>(y, x);
            beyond += valid.at<std::uint8_t>(y, x) && d > 0 && d < farther && contrast.at<std::uint8_t>(y, x);
        }
        seenPast += beyond >= kBeyondShare * (runRow - top + 1);
    }
    return unmatchedColumns > 0 && seenPast >= kSeenPastColumns * unmatchedColumns;
}

/// Where a grid's ground, seen from the bottom of the image, goes on unmatched: the first run of kHiddenRows rows that
/// are mostly unmatched (and hold no obstacle) above a row where the ground was seen. Every ray below the horizon
/// meets the ground at the profile's depth for its row unless something nearer is in the way, so an unmatched row
/// above seen ground hides something at most that far: a plain wall standing on it, or ground too plain to match
/// (then the grid is blocked short of what it could be, on the safe side), unless the view is seenBeyond it. The
/// depth returned is that of the ground last seen below the run, the nearer bound of where the wall stands (the
/// run's own row lies above the wall's foot band: the rendered real-camera room read up to 22.9 % beyond its wall
/// from there, 14.0 % from the last seen ground). Only rows whose ground is within tOf (nearer than z_f) are judged;
/// none when the run is not found.
std::optional<double> hiddenGroundDepth(const cv::Mat& classes, const cv::Mat& valid, const cv::Mat& disparity,
                                        LazyContrast& contrast, const FlightLevel& level, double tOf, double fB, int u1, int u2) {
    constexpr int kHiddenRows = 4;
    constexpr double kGroundShare = 0.2, kUnmatchedShare = 0.5, kObstacleShare = 0.05;
    const int width = u2 - u1;
    // A depth that cannot be computed (no slope, a broken f B) judges nothing here; obstacles still block as ever.
    if (width <= 0 || !(level.groundSlope > 0) || !(fB > 0) || !(tOf > 0)) return std::nullopt;
    bool groundSeen = false;
    int run = 0, runStart = -1, lastGroundRow = -1;
    // Only columns whose ground was seen below can hide it: the matcher's unmatched left border, or a self mask,
    // never matches at all (EuRoC with sgm: half the left grid, blocked at 1.5 m in front of a cushion at 2.4 m).
    std::vector<char> groundColumn(static_cast<std::size_t>(width), 0);
    int groundColumns = 0;
    const double horizon = level.horizonAt(0.5 * (u1 + u2 - 1));  // in the grid's middle column
    for (int y = classes.rows - 1; y >= 0; --y) {
        const double groundDisparity = level.groundSlope * (y - horizon);
        if (!(groundDisparity >= tOf)) break;  // the ground of this row and above is beyond z_f (or above the horizon)
        const std::uint8_t* c = classes.ptr<std::uint8_t>(y);
        const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
        int road = 0, obstacle = 0, unmatched = 0;
        for (int x = u1; x < u2; ++x) {
            char& seenHere = groundColumn[static_cast<std::size_t>(x - u1)];
            if (!m[x])
                unmatched += seenHere;
            else if (c[x] == kRoad) {
                ++road;
                groundColumns += !seenHere;
                seenHere = 1;
            } else if (c[x] == kObstacle)
                ++obstacle;
        }
        if (road >= kGroundShare * width) {
            groundSeen = true;
            lastGroundRow = y;
            run = 0;
        } else if (groundSeen && unmatched >= kUnmatchedShare * groundColumns && obstacle <= kObstacleShare * width) {
            if (run++ == 0) runStart = y;
            if (run >= kHiddenRows) {
                const double hiddenDisparity = level.groundSlope * (runStart - horizon);
                // Seen past, the rows up to the horizon hold no wall at this depth or beyond: nothing is hidden.
                if (seenBeyond(valid, disparity, contrast.mask(), groundColumn, level, hiddenDisparity, horizon, runStart,
                               kHiddenRows, u1, u2))
                    return std::nullopt;
                // What hides the run stands between the ground last seen and the run: the nearer bound is the safe one.
                return fB / (level.groundSlope * (lastGroundRow - horizon));
            }
        } else {
            run = 0;
        }
    }
    return std::nullopt;
}

/// Whether a component of `areaPx` pixels whose larger bounding-box side is `sidePx` passes regions.min_area_px and
/// regions.min_size_m: at its mean disparity a pixel spans B / d metres. A size that cannot be known (a disparity or
/// baseline that is not positive, NaN) keeps the component: never drop what cannot be sized.
bool largeEnough(int areaPx, int sidePx, double meanDisparity, double baselineM, const RegionParams& params) {
    if (areaPx < params.minAreaPx) return false;
    if (params.minSizeM <= 0 || !(meanDisparity > 0) || !(baselineM > 0)) return true;
    return !(sidePx * baselineM / meanDisparity < params.minSizeM);
}

/// One obstacle pixel and its disparity; a thin object's centre also holds the columns [from, to] the image shows the
/// object in, between the outermost edges of its row run (the run's middle is not where the object is: the window
/// spreads it most into the side the right camera cannot see, 7 px left of the rendered field's 3 px pole at 15.5 m
/// against 1 px right, which put its centres in the grid left of it). Every grid those columns reach is blocked.
struct ObstaclePixel {
    int x;
    float disparity;
    int from = x, to = x;
};

/// Grey levels (of 255) of the step an object narrower than the matching window must show at its side: over its row
/// runs, the median of each run's largest step between neighbouring pixels across it and up to kMatchedShortPx pixels
/// beyond it each side (never more than the window's spread). The matcher sees such an object only through that edge.
/// Measured on the rendered field's frame 20: its thin pole 72-93 levels; the specks a noisy camera matches in plain
/// sky and on plain walls (rendered field and room, real camera) 1-8.
constexpr double kThinObjectStep = 16;
/// A run can end inside the object's outline: the forest's branch tip (frame 37) was matched up to 2 px short of its
/// end, the step lying between the second and third pixel beyond (with only the first counted its grid read the trunk
/// behind it, 9.7 m for 2.7 m). Counted out to the window's spread (5 px), the noisy sky's specks beside a branch
/// borrowed its edge: a grid of the real-camera forest read 3.6 m in front of a branch at 9.6 m, in 3 frames.
constexpr int kMatchedShortPx = 3;

/// Whether a thin component's centres lie at one depth, as an upright object's do: their disparities' 5th to 95th
/// percentile within kUprightSpreadShare of their median, or kUprightSpreadPx. A thin line on the ground (a lane
/// marking, a kerb's edge) recedes along its rows instead: on Karlsruhe one such component ran from 19 to 90 px
/// (17 to 4 m), and its nearest rows blocked a grid beside the lane at 4 m. Disparities that are not finite never
/// make an object upright.
constexpr double kUprightSpreadShare = 0.2, kUprightSpreadPx = 1.0;
bool upright(const std::vector<ObstaclePixel>& centres) {
    std::vector<float> d;
    d.reserve(centres.size());
    for (const ObstaclePixel& p : centres)
        if (std::isfinite(p.disparity)) d.push_back(p.disparity);
    if (d.empty()) return false;
    std::sort(d.begin(), d.end());
    const auto at = [&](double share) { return d[static_cast<std::size_t>(share * static_cast<double>(d.size() - 1))]; };
    return at(0.95) - at(0.05) <= std::max(kUprightSpreadPx, kUprightSpreadShare * at(0.5));
}

/// The sideways erosion takes back the window's spread at an object's outline, but it erases outright an object
/// narrower than the window: a pole or a post (the rendered field's 3 px pole at 17.7 m, matched 7 px wide, left its
/// grid free). Each component of `before` that has no pixel in `keptAfter` (the kept components of the eroded
/// class), passes the size tests on its own area and extent and shows the edge a thin object has in `gray`
/// (kThinObjectStep; not judged without a usable image: then kept) and stands at one depth (upright) keeps the
/// middle pixel of each of its row runs, where the object is: one list per such component. What it erases without an edge is what
/// the erosion always erased: specks a noisy camera matches in plain sky or on a plain wall.
std::vector<std::vector<ObstaclePixel>> centresOfErasedComponents(const cv::Mat& before, const cv::Mat& keptAfter,
                                                                  const cv::Mat& disparity, double baselineM,
                                                                  const RegionParams& params, const cv::Mat& gray, int spreadPx) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(before, labels, stats, centroids, 8, CV_32S);
    std::vector<char> survives(static_cast<std::size_t>(n), 0);
    std::vector<double> disparitySum(static_cast<std::size_t>(n), 0.0);
    for (int y = 0; y < labels.rows; ++y) {
        const int* l = labels.ptr<int>(y);
        const std::uint8_t* k = keptAfter.ptr<std::uint8_t>(y);
        const float* d = disparity.ptr<float>(y);
        for (int x = 0; x < labels.cols; ++x)
            if (l[x] > 0) {
                if (k[x]) survives[static_cast<std::size_t>(l[x])] = 1;
                disparitySum[static_cast<std::size_t>(l[x])] += d[x];
            }
    }
    std::vector<int> candidate(static_cast<std::size_t>(n), -1);
    int candidates = 0;
    for (int l = 1; l < n; ++l) {
        const int area = stats.at<int>(l, cv::CC_STAT_AREA);
        const int sidePx = std::max(stats.at<int>(l, cv::CC_STAT_WIDTH), stats.at<int>(l, cv::CC_STAT_HEIGHT));
        if (!survives[static_cast<std::size_t>(l)] &&
            largeEnough(area, sidePx, disparitySum[static_cast<std::size_t>(l)] / area, baselineM, params))
            candidate[static_cast<std::size_t>(l)] = candidates++;
    }
    if (candidates == 0) return {};
    std::vector<std::vector<ObstaclePixel>> centres(static_cast<std::size_t>(candidates));
    std::vector<std::vector<double>> steps(static_cast<std::size_t>(candidates));  // per candidate, each row run's step
    const bool judged = usableGreyImage(gray, labels.size());
    // A deeper image's steps count in 255ths of its range, as the reference matchers' 8-bit conversion scales it.
    const double toLevels = judged && gray.depth() == CV_16U ? eightBitScaleOf(gray) : 1.0;
    const int beyond = std::max(1, std::min(spreadPx, kMatchedShortPx));  // pixels beyond the run that the edge may lie at
    const auto level = [&](const int y, const int x) {
        return gray.depth() == CV_16U ? gray.at<std::uint16_t>(y, x) * toLevels
                                      : static_cast<double>(gray.at<std::uint8_t>(y, x));
    };
    for (int y = 0; y < labels.rows; ++y) {
        const int* l = labels.ptr<int>(y);
        const float* d = disparity.ptr<float>(y);
        for (int x = 0; x < labels.cols;) {
            int end = x + 1;
            while (end < labels.cols && l[end] == l[x]) ++end;
            if (const int c = l[x] > 0 ? candidate[static_cast<std::size_t>(l[x])] : -1; c >= 0) {
                const int middle = (x + end - 1) / 2;
                ObstaclePixel centre{middle, d[middle]};
                if (judged) {
                    double step = 0;
                    int firstEdge = -1, lastEdge = -1;  // the outermost steps of a thin object's size: it lies between them
                    for (int k = std::max(0, x - beyond); k < std::min(labels.cols - 1, end + beyond - 1); ++k) {
                        const double here = std::abs(level(y, k + 1) - level(y, k));
                        step = std::max(step, here);
                        if (here >= kThinObjectStep) lastEdge = k, firstEdge = firstEdge < 0 ? k : firstEdge;
                    }
                    steps[static_cast<std::size_t>(c)].push_back(step);
                    if (firstEdge >= 0) {
                        centre.from = firstEdge < lastEdge ? firstEdge + 1 : std::min(middle, firstEdge + 1);
                        centre.to = firstEdge < lastEdge ? lastEdge : std::max(middle, lastEdge);
                    }
                }
                centres[static_cast<std::size_t>(c)].push_back(centre);
            }
            x = end;
        }
    }
    std::vector<std::vector<ObstaclePixel>> out;
    for (std::size_t c = 0; c < centres.size(); ++c) {
        auto& runSteps = steps[c];
        if (judged) {
            const auto median = runSteps.begin() + static_cast<std::ptrdiff_t>(runSteps.size() / 2);
            std::nth_element(runSteps.begin(), median, runSteps.end());
            if (*median < kThinObjectStep) continue;
        }
        if (!upright(centres[c])) continue;
        out.push_back(std::move(centres[c]));
    }
    return out;
}

}  // namespace

std::optional<FlightLevel> flightLevelAt(double horizonRow, double cy, double focalPx, double disparityNoisePx) {
    if (!(focalPx > 0) || !(std::abs(horizonRow - cy) <= focalPx)) return std::nullopt;  // tan 45 deg = 1; NaN fails too
    return FlightLevel{horizonRow, disparityNoisePx};
}

std::optional<FlightLevel> flightLevelOf(double s0, double s1, double cy, double focalPx, double disparityNoisePx, double s2, double x0) {
    if (!(s1 > 0)) return std::nullopt;
    auto level = flightLevelAt(-s0 / s1, cy, focalPx, disparityNoisePx);
    if (level) {
        level->groundSlope = s1;
        level->horizonSlope = std::isfinite(s2) ? -s2 / s1 : 0.0;
        level->horizonColumn = x0;
    }
    return level;
}

std::vector<std::pair<int, int>> gridColumns(int width, int grids) {
    std::vector<std::pair<int, int>> out;
    if (width <= 0 || grids <= 0) return out;
    const int step = (width + grids - 1) / grids;  // padded width / grids
    for (int g = 0; g < grids; ++g) {
        const int u1 = g * step, u2 = std::min(width, (g + 1) * step);
        if (u1 < u2) out.push_back({u1, u2});  // with heavy padding the last grids would be empty: dropped
    }
    return out;
}

Regions buildRegions(const cv::Mat& classes, const cv::Mat& disparity, const ViewGeometry& view, const RegionParams& params,
                     int spreadPx, const cv::Mat& valid, const std::optional<FlightLevel>& level, const cv::Mat& gray) {
    Regions out;
    out.maxDistanceCm = sectorMaxDistanceCm(view.farthestM);
    out.fovLeftDeg = bearingDeg(0, view);
    out.fovRightDeg = bearingDeg(view.width, view);
    const auto columns = gridColumns(classes.cols, params.grids);
    if (classes.cols % params.grids != 0)
        out.note = "regions.grids = " + std::to_string(params.grids) + " does not divide the width " + std::to_string(classes.cols) +
                   ": padded on the right, the last grid is " + std::to_string(columns.back().second - columns.back().first) + " px wide";

    // Obstacle components, then their disparities bucketed per (grid, component).
    cv::Mat labels, stats, centroids;
    cv::Mat obstacles = classes == kObstacle;
    if (params.flightBand && level) {
        out.flightLevel = level;
        out.clearanceAboveM = params.clearanceAboveM;
        out.aboveFlightLevelPx = clearAboveFlightLevel(obstacles, disparity, view.baselineM, *level, params.clearanceAboveM);
    }
    cv::Mat beforeErosion;
    if (spreadPx > 0) {
        beforeErosion = obstacles.clone();
        cv::erode(obstacles, obstacles, cv::getStructuringElement(cv::MORPH_RECT, {2 * spreadPx + 1, 1}));
    }
    const int n = cv::connectedComponentsWithStats(obstacles, labels, stats, centroids, 8, CV_32S);
    std::vector<int> compact(static_cast<std::size_t>(n), -1);
    // Physical size: a component's mean disparity gives its depth, where a pixel spans Z / f = B / d metres; its
    // larger bounding-box side (widened again by the erosion) must reach regions.min_size_m.
    std::vector<double> disparitySum(static_cast<std::size_t>(n), 0.0);
    if (params.minSizeM > 0)
        for (int y = 0; y < labels.rows; ++y) {
            const int* l = labels.ptr<int>(y);
            const float* d = disparity.ptr<float>(y);
            for (int x = 0; x < labels.cols; ++x)
                if (l[x] > 0) disparitySum[static_cast<std::size_t>(l[x])] += d[x];
        }
    int kept = 0;
    for (int l = 1; l < n; ++l) {
        const int area = stats.at<int>(l, cv::CC_STAT_AREA);
        const int sidePx = std::max(stats.at<int>(l, cv::CC_STAT_WIDTH) + 2 * spreadPx, stats.at<int>(l, cv::CC_STAT_HEIGHT));
        if (largeEnough(area, sidePx, disparitySum[static_cast<std::size_t>(l)] / area, view.baselineM, params))
            compact[static_cast<std::size_t>(l)] = kept++;
    }
    // Components the erosion erased, or left only a remnant too small to keep, keep their centres (a pole matched 11 px
    // wide on one row must not vanish where one 10 px wide stays).
    std::vector<std::vector<ObstaclePixel>> erased;
    if (spreadPx > 0) {
        cv::Mat keptAfterErosion(labels.size(), CV_8U, cv::Scalar(0));
        for (int y = 0; y < labels.rows; ++y) {
            const int* l = labels.ptr<int>(y);
            std::uint8_t* k = keptAfterErosion.ptr<std::uint8_t>(y);
            for (int x = 0; x < labels.cols; ++x) k[x] = l[x] > 0 && compact[static_cast<std::size_t>(l[x])] >= 0 ? 255 : 0;
        }
        erased = centresOfErasedComponents(beforeErosion, keptAfterErosion, disparity, view.baselineM, params, gray, spreadPx);
    }
    const int step = columns.empty() ? 1 : columns.front().second - columns.front().first;
    const int firstCentreBucket = kept;  // the erased components' centres follow as components of their own
    kept += static_cast<int>(erased.size());
    std::vector<std::vector<float>> buckets(columns.size() * static_cast<std::size_t>(kept));
    const auto bucket = [&](int x, int c) -> std::vector<float>& {
        return buckets[static_cast<std::size_t>(x / step) * static_cast<std::size_t>(kept) + static_cast<std::size_t>(c)];
    };
    if (firstCentreBucket > 0)
        for (int y = 0; y < labels.rows; ++y) {
            const int* l = labels.ptr<int>(y);
            const float* d = disparity.ptr<float>(y);
            for (int x = 0; x < labels.cols; ++x) {
                if (l[x] <= 0) continue;
                const int c = compact[static_cast<std::size_t>(l[x])];
                if (c >= 0) bucket(x, c).push_back(d[x]);
            }
        }
    for (std::size_t i = 0; i < erased.size(); ++i)
        for (const ObstaclePixel& p : erased[i])
            for (int g = p.from / step; g <= std::min(p.to / step, static_cast<int>(columns.size()) - 1); ++g)
                bucket(g * step, firstCentreBucket + static_cast<int>(i)).push_back(p.disparity);

    const double zFar = view.farthestM, fB = view.focalPx * view.baselineM, tOf = fB / zFar;
    LazyContrast contrast(gray, classes.size());
    for (std::size_t g = 0; g < columns.size(); ++g) {
        GridRegion region;
        region.u1 = columns[g].first;
        region.u2 = columns[g].second;
        // The nearest obstacle of the grid: the largest d95 of its components (f B / d95 is the depth).
        float d95 = 0;
        for (int c = 0; c < kept; ++c) {
            auto& values = buckets[g * static_cast<std::size_t>(kept) + static_cast<std::size_t>(c)];
            if (!values.empty()) d95 = std::max(d95, percentile95(values));
        }
        // An obstacle whose depth comes out NaN or negative (a broken calibration) is taken as touching the
        // camera, never as far or free.
        double z = d95 > 0 ? view.focalPx * view.baselineM / d95 : zFar;
        if (!(z >= 0)) z = 0;
        region.blocked = z < zFar;
        region.zM = std::min(z, zFar);
        if (!valid.empty()) {
            const cv::Mat strip = valid.colRange(region.u1, region.u2);
            region.seen = static_cast<double>(cv::countNonZero(strip)) >= kMinSeenFraction * static_cast<double>(strip.total());
        }
        if (params.hiddenGroundBlocks && level && region.seen && !valid.empty()) {
            const auto hidden = hiddenGroundDepth(classes, valid, disparity, contrast, *level, tOf, fB, region.u1, region.u2);
            if (hidden && *hidden < region.zM) {
                region.zM = std::max(0.0, *hidden);
                region.blocked = true;
                region.groundHidden = true;
            }
        }
        out.grids.push_back(region);
    }
    completeRegions(out, view, params);
    return out;
}

void completeRegions(Regions& regions, const ViewGeometry& view, const RegionParams& params) {
    const double zFar = view.farthestM, wr = params.marginM;
    for (GridRegion& region : regions.grids) {
        const double xLeft = (region.u1 - view.cx) * region.zM / view.focalPx;
        const double xRight = (region.u2 - view.cx) * region.zM / view.focalPx;
        region.area = alongRays(xLeft, xRight, region.zM, zFar);
        // Dilated: the front moves out by w_r on both sides and w_r nearer (never behind the camera).
        region.margin = region.blocked ? alongRays(xLeft - wr, xRight + wr, std::max(1e-3, region.zM - wr), zFar) : region.area;
    }
    regions.waypoint = chooseWaypoint(regions.grids, view, params);
    regions.sectorsCm = toSectors(regions.grids, view, params.mountYawDeg);
    if (params.mountForwardM != 0 || params.mountRightM != 0)
        regions.sectorsCm = fromVehicleCentre(regions.sectorsCm, sectorMaxDistanceCm(view.farthestM), params.mountForwardM, params.mountRightM);
}

SectorsCm fromVehicleCentre(const SectorsCm& cameraSectors, std::uint16_t maxDistanceCm, double forwardM, double rightM) {
    if (forwardM == 0 && rightM == 0) return cameraSectors;
    SectorsCm out = cameraSectors;
    std::array<double, kSectorCount> nearest;
    nearest.fill(std::numeric_limits<double>::infinity());
    auto place = [&](double bearingDeg, double rangeM) {
        const double x = forwardM + rangeM * std::cos(bearingDeg / kDegPerRad), y = rightM + rangeM * std::sin(bearingDeg / kDegPerRad);
        double b = std::atan2(y, x) * kDegPerRad;
        if (b < 0) b += 360.0;
        const int bin = static_cast<int>(std::lround(b / kSectorDeg)) % kSectorCount;
        nearest[static_cast<std::size_t>(bin)] = std::min(nearest[static_cast<std::size_t>(bin)], std::hypot(x, y));
        return std::hypot(x, y);
    };
    for (int i = 0; i < kSectorCount; ++i) {
        const std::uint16_t cm = cameraSectors[static_cast<std::size_t>(i)];
        if (cm == kSectorUnknown || cm > maxDistanceCm) continue;
        const double rangeM = cm / 100.0, centre = i * kSectorDeg;
        place(centre - kSectorDeg / 2, rangeM);
        place(centre + kSectorDeg / 2, rangeM);
        const double own = place(centre, rangeM);
        nearest[static_cast<std::size_t>(i)] = std::min(nearest[static_cast<std::size_t>(i)], own);
    }
    for (int i = 0; i < kSectorCount; ++i)
        if (std::isfinite(nearest[static_cast<std::size_t>(i)])) out[static_cast<std::size_t>(i)] = sectorDistanceCm(nearest[static_cast<std::size_t>(i)], maxDistanceCm);
    return out;
}

void GridConfirmation::apply(Regions& regions, const ViewGeometry& view, const RegionParams& params, std::int64_t frameIndex,
                             double timestampS) {
    std::vector<std::pair<int, int>> columns;
    for (const auto& g : regions.grids) columns.push_back({g.u1, g.u2});
    const FrameSequence::Step step = m_sequence.advance(frameIndex, timestampS);
    const bool sameFrame = step == FrameSequence::Step::Same && !m_history.empty();
    if (columns != m_columns || step == FrameSequence::Step::Restart) {
        m_history.clear();
        m_columns = columns;
    }
    std::vector<Seen> now;
    for (const auto& g : regions.grids) now.push_back({g.blocked, g.zM});
    if (sameFrame && !m_history.empty()) m_history.back() = std::move(now);
    else m_history.push_back(std::move(now));
    const std::size_t window = static_cast<std::size_t>(std::max(params.confirmWindow, params.confirmFrames));
    while (m_history.size() > window) m_history.erase(m_history.begin());
    if (params.confirmFrames <= 1) return;  // every frame as it comes
    for (std::size_t i = 0; i < regions.grids.size(); ++i) {
        GridRegion& g = regions.grids[i];
        int blocked = 0;
        double nearest = view.farthestM;
        for (const auto& frame : m_history)
            if (frame[i].blocked) {
                ++blocked;
                nearest = std::min(nearest, frame[i].zM);
            }
        const bool blockedNow = m_history.back()[i].blocked;
        g.blocked = blocked >= params.confirmFrames;
        g.zM = g.blocked ? nearest : view.farthestM;
        // Blocked now but not confirmed yet: unknown, never free (the waypoint avoids it, the sector says "no data").
        if (blockedNow && !g.blocked) g.seen = false;
        g.groundHidden = g.groundHidden && g.blocked;  // this frame's reason, kept only while the grid is reported blocked
    }
    completeRegions(regions, view, params);
}

Waypoint chooseWaypoint(const std::vector<GridRegion>& grids, const ViewGeometry& view, const RegionParams& params) {
    const double zFar = view.farthestM;
    const double fovLeft = (0 - view.cx) * zFar / view.focalPx, fovRight = (view.width - view.cx) * zFar / view.focalPx;
    // Blocked intervals of the far edge (the dilated regions' rear edges), merged, clipped to the field of view.
    std::vector<std::pair<double, double>> blocked;
    for (const auto& g : grids)
        if (g.blocked || !g.seen) blocked.push_back({g.margin.rearLeft.x, g.margin.rearRight.x});  // unseen is not free
    std::sort(blocked.begin(), blocked.end());
    std::vector<std::pair<double, double>> free;
    double cursor = fovLeft;
    for (const auto& [a, b] : blocked) {
        if (a > cursor) free.push_back({cursor, std::min(a, fovRight)});
        cursor = std::max(cursor, b);
        if (cursor >= fovRight) break;
    }
    if (cursor < fovRight) free.push_back({cursor, fovRight});

    // The target and where its line of sight crosses the far edge.
    const double beta = params.targetBearingDeg / kDegPerRad;
    const cv::Point2d target(params.targetDistanceM * std::sin(beta), params.targetDistanceM * std::cos(beta));
    // Outside the field of view is unknown, not free: a target there is approached at the view's edge.
    const double xTarget = std::clamp(zFar * std::tan(beta), fovLeft, fovRight);
    Waypoint best;
    double bestLength = std::numeric_limits<double>::infinity();
    for (const auto& [a, b] : free) {
        if (b - a <= 1e-9) continue;
        // The point of this free interval nearest the target's line of sight: the bypass on that side.
        const cv::Point2d p(std::clamp(xTarget, a, b), zFar);
        const double length = std::hypot(p.x, p.y) + std::hypot(target.x - p.x, target.y - p.y);
        if (length < bestLength) {
            bestLength = length;
            best.rotate = false;
            best.xM = p.x;
            best.zM = p.y;
            best.side = p.x < xTarget ? "left" : p.x > xTarget ? "right" : "ahead";
        }
    }
    return best;
}

SectorsCm toSectors(const std::vector<GridRegion>& grids, const ViewGeometry& view, double mountYawDeg) {
    SectorsCm out;
    const std::uint16_t maxCm = sectorMaxDistanceCm(view.farthestM);
    const double left = bearingDeg(0, view) + mountYawDeg, right = bearingDeg(view.width, view) + mountYawDeg;
    for (int i = 0; i < kSectorCount; ++i) {
        double centre = i * kSectorDeg;
        if (centre > 180.0) centre -= 360.0;
        // Bring the sector next to the field of view's bearings (both are within (-180, 180] plus the yaw).
        while (centre - left > 180.0) centre -= 360.0;
        while (left - centre > 180.0) centre += 360.0;
        const double lo = centre - kSectorDeg / 2, hi = centre + kSectorDeg / 2;
        if (hi <= left || lo >= right) {
            out[static_cast<std::size_t>(i)] = kSectorUnknown;
            continue;
        }
        double nearest = std::numeric_limits<double>::infinity();
        bool seen = true;  // free only when every grid the sector overlaps was seen
        for (const auto& g : grids) {
            const double a = std::max(lo, bearingDeg(g.u1, view) + mountYawDeg);
            const double b = std::min(hi, bearingDeg(g.u2, view) + mountYawDeg);
            if (a >= b) continue;
            seen &= g.seen || g.blocked;
            if (!g.blocked) continue;
            // Range to the grid's front plane, nearest where the bearing is closest to the camera axis.
            const double axis = std::clamp(0.0, a - mountYawDeg, b - mountYawDeg) / kDegPerRad;
            const double range = g.zM / std::cos(axis);
            nearest = range >= 0 ? std::min(nearest, range) : 0.0;  // NaN or negative: touching (never skipped as free)
        }
        out[static_cast<std::size_t>(i)] = nearest != std::numeric_limits<double>::infinity() ? sectorDistanceCm(nearest, maxCm)
                                           : seen                                           ? static_cast<std::uint16_t>(maxCm + 1)
                                                                                            : kSectorUnknown;
    }
    return out;
}

std::uint16_t sectorDistanceCm(double metres, std::uint16_t maxCm) {
    // Saturating: NaN and negative ranges are an obstacle at 0, anything beyond max_distance is at max_distance
    // (never max + 1, "free", and never a value that wraps in the uint16).
    if (!(metres > 0)) return 0;
    const double cm = std::round(metres * 100.0);
    return cm >= maxCm ? maxCm : static_cast<std::uint16_t>(cm);
}

}  // namespace parallax::ground
