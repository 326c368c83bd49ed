#include "ground/ground.hpp"

#include "base/grey_scale.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <opencv2/imgproc.hpp>

namespace parallax::ground {

cv::Mat vDisparity(const cv::Mat& disparity, const cv::Mat& valid, int maxDisparity) {
    cv::Mat v(disparity.rows, maxDisparity + 1, CV_32S, cv::Scalar(0));
    for (int y = 0; y < disparity.rows; ++y) {
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
        int* row = v.ptr<int>(y);
        for (int x = 0; x < disparity.cols; ++x) {
            if (!m[x] || !(d[x] >= 0)) continue;
            const int i = static_cast<int>(d[x] + 0.5f);  // d >= 0: truncation of d + 0.5 rounds (lround costs a libm call)
            if (i <= maxDisparity) ++row[i];
        }
    }
    return v;
}

cv::Mat uDisparity(const cv::Mat& disparity, const cv::Mat& valid, int maxDisparity) {
    cv::Mat u(maxDisparity + 1, disparity.cols, CV_32S, cv::Scalar(0));
    for (int y = 0; y < disparity.rows; ++y) {
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
        for (int x = 0; x < disparity.cols; ++x) {
            if (!m[x] || !(d[x] >= 0)) continue;
            const int i = static_cast<int>(d[x] + 0.5f);
            if (i <= maxDisparity) ++u.at<int>(i, x);
        }
    }
    return u;
}

namespace {

/// Weighted sums for a least-squares line d = slope t + intercept (t: a row for the profile, a column offset for
/// its roll term).
struct LineSums {
    double sw = 0, sy = 0, sx = 0, syy = 0, sxy = 0;  // w, w t, w d, w t^2, w t d
    void add(double w, double t, double d) {
        sw += w;
        sy += w * t;
        sx += w * d;
        syy += w * t * t;
        sxy += w * t * d;
    }
    double det() const { return sw * syy - sy * sy; }
    /// The line's slope and intercept; det() must not be 0.
    std::pair<double, double> line() const {
        const double slope = (sw * sxy - sy * sx) / det();
        return {slope, (sx - slope * sy) / sw};
    }
};

/// How refineOnDisparities reads a row's ground disparity from the pixels near the line.
enum class RowEstimate {
    Median,    ///< the median of the band (the design's refinement)
    Farthest,  ///< the farthest dense 0.5 px cluster of the band, then rows of another surface weigh nothing
};

/// Refines a profile on the disparities themselves: per row, an estimate from the pixels near the line (robust to
/// an obstacle standing in the row), then a line through those weighted by their counts; twice, the second time in
/// a narrower band. Removes the vote quantisation (and the Hough fit's half-line offset of the leftmost edge).
///
/// RowEstimate::Farthest is for the densest fit. A row's rays hit the ground at one depth unless something nearer
/// stands in the way, so the ground is the farthest surface of its row: the estimate is the median of the farthest
/// 0.5 px cluster that holds at least 30 % of the band's densest one (a kerb or a pavement beside the road does
/// not lift the road). And where the ground ends (a room's far wall, a street's facades) the band's rows hold only
/// the wall: a Tukey-weighted line (rows more than kTukeyPx off it weigh nothing) keeps them from tilting the
/// ground towards the wall's constant disparity, which least squares did (in the sim room a start at 0.087 px/row
/// refitted to 0.064; the floor's is 0.080).
RoadProfile refineOnDisparities(RoadProfile fit, const cv::Mat& disparity, const cv::Mat& valid, RowEstimate estimate) {
    // Per-row estimates from a histogram of 1/32 px bins over the band (cheaper than sorting the row).
    constexpr float kBinsPerPx = 32.0f;
    constexpr int kClusterBins = 16;    // 0.5 px
    constexpr double kTukeyPx = 0.6;    // about the matching noise plus the rows' 1/32 px steps
    struct RowPoint {
        double row, disparity, weight;
    };
    std::vector<int> histogram, window;
    std::vector<RowPoint> points;
    for (const double band : {2.0, 1.0}) {
        histogram.assign(static_cast<std::size_t>(2 * band * kBinsPerPx) + 1, 0);
        points.clear();
        for (int y = 0; y < disparity.rows; y += 2) {  // every other row: plenty for two parameters, half the time
            const double expected = fit.s1 * y + fit.s0;
            if (expected < 1) continue;
            const float* d = disparity.ptr<float>(y);
            const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
            const float lo = static_cast<float>(expected - band), hi = static_cast<float>(expected + band);
            std::fill(histogram.begin(), histogram.end(), 0);
            int count = 0;
            for (int x = 0; x < disparity.cols; ++x)
                if (m[x] && d[x] >= lo && d[x] <= hi) {
                    ++histogram[static_cast<std::size_t>((d[x] - lo) * kBinsPerPx + 0.5f)];
                    ++count;
                }
            if (count < 3) continue;
            int first = 0, end = static_cast<int>(histogram.size());
            if (estimate == RowEstimate::Farthest) {
                // Counts of every 0.5 px window; the first (farthest) one holding 30 % of the densest, climbed to
                // its local maximum.
                const int windows = static_cast<int>(histogram.size()) - kClusterBins + 1;
                window.assign(static_cast<std::size_t>(windows), 0);
                int sum = 0, densest = 0;
                for (int i = 0; i < static_cast<int>(histogram.size()); ++i) {
                    sum += histogram[static_cast<std::size_t>(i)] - (i >= kClusterBins ? histogram[static_cast<std::size_t>(i - kClusterBins)] : 0);
                    if (i + 1 < kClusterBins) continue;
                    window[static_cast<std::size_t>(i + 1 - kClusterBins)] = sum;
                    densest = std::max(densest, sum);
                }
                const int needed = std::max(3, (3 * densest + 9) / 10);
                int i = 0;
                while (i < windows && window[static_cast<std::size_t>(i)] < needed) ++i;
                while (i + 1 < windows && window[static_cast<std::size_t>(i + 1)] >= window[static_cast<std::size_t>(i)]) ++i;
                if (i >= windows) continue;
                first = i;
                end = i + kClusterBins;
                count = window[static_cast<std::size_t>(i)];
            }
            int bin = first;
            for (int seen = histogram[static_cast<std::size_t>(first)]; 2 * seen <= count && bin + 1 < end;
                 seen += histogram[static_cast<std::size_t>(++bin)]) {}
            points.push_back({static_cast<double>(y), lo + bin / kBinsPerPx, static_cast<double>(count)});
        }
        // Weighted least squares; with the farthest estimate, Tukey reweighting from the current line. Where no row
        // lies within kTukeyPx of the line (a noisy wide-range road, a start off by more than that), the plain
        // weighted line is used for that pass instead of keeping the start.
        const int passes = estimate == RowEstimate::Farthest ? 5 : 1;
        for (int pass = 0; pass < passes; ++pass) {
            LineSums plain, tukey;
            for (const RowPoint& q : points) {
                plain.add(q.weight, q.row, q.disparity);
                if (estimate != RowEstimate::Farthest) continue;
                const double r = (q.disparity - (fit.s1 * q.row + fit.s0)) / kTukeyPx;
                if (std::abs(r) < 1) tukey.add(q.weight * (1 - r * r) * (1 - r * r), q.row, q.disparity);
            }
            const LineSums& used = estimate == RowEstimate::Farthest && tukey.sw >= 10 ? tukey : plain;
            if (used.sw < 10 || std::abs(used.det()) < 1e-9) return fit;
            const auto [s1, s0] = used.line();
            fit = {s1, s0};
        }
    }
    return fit;
}

/// The roll term of a profile line: the ground as a plane in disparity space, d = s1 y + s0 + s2 (x - x0), with
/// the line's slope kept and its offset and s2 refitted. A rolled camera sees the ground's disparity rise across each
/// row (EuRoC V1_01: 2 px from the left edge to the right; the rendered clips' 3 degree sway: 1.2 px), which a line
/// in V-disparity holds only as a blur: the near end of a row stood above the line as obstacle.
///
/// The start: in each of 8 column strips the ground's offset from the line, the densest 0.5 px of the strip's
/// residuals d - (s1 y + s0) within the largest roll's reach (an upright surface keeps its disparity down a column
/// while the line's grows, so its residuals spread out; the ground's stay together), and a Theil-Sen line through
/// the strips' offsets. Then Tukey-weighted least squares within 1.5, then 1 px of the plane, on every 4th column of
/// every other row. The slope stays the line's: refitted too, it followed the feet of walls (the rendered room's
/// floor went from 0.076 to 0.072 px/row against its true 0.080).
///
/// A wrong roll would class the foot of a wall road, and road leaves the obstacle mask and the sectors; so the
/// plane replaces the line only when it is a ground a camera can see: rolled at most ground.max_roll_deg
/// (|s2| <= s1 tan), its ground spread across the image (a weighted standard deviation of the column of at least
/// an eighth of the width, a fifth of the weight on each side of x0; a sixth refused KITTI 000005's road between
/// its parked cars, 0.16 of the width), about where the line was in the middle column,
/// and bringing more of the ground within 1 px of it than the line did in each half of the image (neither side lost
/// to pay for the other) and 2 % more in all.
RoadProfile fitRollingGround(const RoadProfile& line, const cv::Mat& disparity, const cv::Mat& valid, double maxRollDeg) {
    RoadProfile fit = line;
    fit.x0 = 0.5 * (disparity.cols - 1);
    // tan rounded to 1e-9: libm's last bit may differ between the desk's x86 and the drone's ARM (FMA or not), and
    // the drone must compute what the desk does (the reach below places samples in histogram bins).
    const double tanMax = std::round(std::tan(std::clamp(maxRollDeg, 0.0, 45.0) * CV_PI / 180.0) * 1e9) / 1e9;
    const double maxRoll = line.s1 * tanMax;
    if (!(maxRoll > 0)) return line;
    // The pixels below the line's horizon, read once: u = x - x0 and their disparity less the line's in their row.
    struct Sample {
        float u, residual;
    };
    std::vector<Sample> samples;
    samples.reserve(static_cast<std::size_t>(disparity.rows / 2 + 1) * static_cast<std::size_t>(disparity.cols / 4 + 1));
    for (int y = 0; y < disparity.rows; y += 2) {
        const double lineAtRow = line.s1 * y + line.s0;
        if (lineAtRow < 1) continue;
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
        for (int x = 0; x < disparity.cols; x += 4)
            if (m[x]) samples.push_back({static_cast<float>(x - fit.x0), static_cast<float>(d[x] - lineAtRow)});
    }
    // The strips' offsets: histograms of residuals in 1/8 px bins over the reach, the densest 0.5 px window.
    constexpr int kStrips = 8, kBinsPerPx = 8, kWindowBins = 4;
    const double reach = maxRoll * fit.x0 + 1.0;
    const int bins = static_cast<int>(2 * reach * kBinsPerPx) + 1;
    std::vector<int> histogram(static_cast<std::size_t>(kStrips * bins), 0);
    const double stripWidth = disparity.cols / static_cast<double>(kStrips);
    for (const Sample& q : samples) {
        if (!(std::abs(q.residual) < reach)) continue;
        const int strip = std::min(kStrips - 1, static_cast<int>((q.u + fit.x0) / stripWidth));
        ++histogram[static_cast<std::size_t>(strip * bins + static_cast<int>((q.residual + reach) * kBinsPerPx))];
    }
    std::vector<cv::Point2d> offsets;  // (strip centre u, offset)
    for (int strip = 0; strip < kStrips; ++strip) {
        const int* h = histogram.data() + static_cast<std::size_t>(strip * bins);
        int best = 0, bestAt = -1, sum = 0;
        for (int b = 0; b < bins; ++b) {
            sum += h[b] - (b >= kWindowBins ? h[b - kWindowBins] : 0);
            if (b + 1 >= kWindowBins && sum > best) best = sum, bestAt = b + 1 - kWindowBins;
        }
        if (best < 20) continue;  // too little of the strip near the line to say
        offsets.emplace_back((strip + 0.5) * stripWidth - fit.x0, (bestAt + 0.5 * kWindowBins) / kBinsPerPx - reach);
    }
    if (offsets.size() < 4) return line;
    std::vector<double> slopes, intercepts;
    for (std::size_t a = 0; a < offsets.size(); ++a)
        for (std::size_t b = a + 1; b < offsets.size(); ++b) slopes.push_back((offsets[b].y - offsets[a].y) / (offsets[b].x - offsets[a].x));
    std::nth_element(slopes.begin(), slopes.begin() + static_cast<std::ptrdiff_t>(slopes.size() / 2), slopes.end());
    fit.s2 = std::clamp(slopes[slopes.size() / 2], -maxRoll, maxRoll);
    for (const cv::Point2d& o : offsets) intercepts.push_back(o.y - fit.s2 * o.x);
    std::nth_element(intercepts.begin(), intercepts.begin() + static_cast<std::ptrdiff_t>(intercepts.size() / 2), intercepts.end());
    double offset = intercepts[intercepts.size() / 2];  // the plane's disparity less the line's at u = 0
    LineSums sums;     // of the residual against u, Tukey-weighted
    double left = 0;  // the weight left of x0
    for (const double band : {1.5, 1.0, 1.0}) {
        sums = {};
        left = 0;
        for (const Sample& q : samples) {
            const double e = (q.residual - offset - fit.s2 * q.u) / band;
            if (!(std::abs(e) < 1)) continue;
            const double w = (1 - e * e) * (1 - e * e);
            sums.add(w, q.u, q.residual);
            if (q.u < 0) left += w;
        }
        if (sums.sw < 50 || !(sums.det() > 0)) return line;
        const auto [s2, intercept] = sums.line();
        offset = intercept;
        if (!std::isfinite(s2) || !std::isfinite(offset)) return line;
        fit.s2 = std::clamp(s2, -maxRoll, maxRoll);
    }
    fit.s0 = line.s0 + offset;
    const double sw = sums.sw, meanU = sums.sy / sw, spread2 = sums.syy / sw - meanU * meanU, eighth = disparity.cols / 8.0;
    if (std::abs(fit.s2) >= maxRoll || spread2 < eighth * eighth || left < 0.2 * sw || left > 0.8 * sw) return line;
    // The plane tilts the line's ground about the middle column; it does not move it. The line may lie below the middle
    // of a rolled row's spread (the farthest-surface estimate takes the row's far end) by up to |s2| x0. Above it only by
    // 0.5 px, plus a quarter of |s2| x0 up to 1 px in all where the rows' one side is matched denser and the line
    // follows it (KITTI 000005 with census: 0.66 px above, |s2| x0 6.8 px): a spurious line's plane moved 0.7-2.3 px
    // down onto whatever was there (a groundless scene's obstacles), a real roll's 0-0.44 px up on the rendered clips.
    const double above = 0.5 + std::min(0.5, 0.25 * std::abs(fit.s2) * fit.x0);
    if (offset < -above || offset > std::abs(fit.s2) * fit.x0 + 0.5) return line;
    std::size_t onLine[2] = {0, 0}, onPlane[2] = {0, 0};  // within 1 px, left and right of x0
    for (const Sample& q : samples) {
        const int side = q.u < 0 ? 0 : 1;
        onLine[side] += std::abs(q.residual) < 1.0f;
        onPlane[side] += std::abs(q.residual - offset - fit.s2 * q.u) < 1.0;
    }
    if (onPlane[0] < onLine[0] || onPlane[1] < onLine[1] || onPlane[0] + onPlane[1] < 1.02 * static_cast<double>(onLine[0] + onLine[1]))
        return line;
    return fit;
}

std::optional<RoadProfile> fitByLeftmostEdges(const cv::Mat& vdisp, const cv::Mat& disparity, const cv::Mat& valid, const GroundParams& p,
                                              double flattest) {
    // 8-bit V-disparity (counts scaled so the strongest bin is 255), blurred, then Canny.
    double maxCount = 0;
    cv::minMaxLoc(vdisp, nullptr, &maxCount);
    if (maxCount <= 0) return std::nullopt;
    cv::Mat img;
    vdisp.convertTo(img, CV_8U, 255.0 / maxCount);
    if (p.blurSigma > 0) cv::GaussianBlur(img, img, {0, 0}, p.blurSigma);
    cv::Mat edges;
    cv::Canny(img, edges, p.cannyLow, p.cannyHigh);
    // Per row keep only the leftmost edge point (the smallest disparity: the far side of the ground line).
    cv::Mat leftmost(edges.size(), CV_8U, cv::Scalar(0));
    for (int y = 0; y < edges.rows; ++y) {
        const std::uint8_t* e = edges.ptr<std::uint8_t>(y);
        for (int x = 1; x < edges.cols; ++x)  // disparity 0 is the sky and the far field, never the ground's edge
            if (e[x]) {
                leftmost.at<std::uint8_t>(y, x) = 255;
                break;
            }
    }
    std::vector<cv::Vec3f> lines;  // rho, theta, votes
    // Only normals of lines x = s1 y + s0 with s1 = -tan(theta) > T_s are voted for: theta in (pi/2, pi - atan(T_s)).
    cv::HoughLines(leftmost, lines, 1, CV_PI / 720, p.houghVotes, 0, 0, CV_PI / 2 + CV_PI / 720, CV_PI - std::atan(p.minSlope));
    // The strongest line rising from top-left to bottom-right: x = s1 y + s0 with s1 > T_s.
    for (const auto& l : lines) {
        const double rho = l[0], theta = l[1], c = std::cos(theta), s = std::sin(theta);
        if (std::abs(c) < 1e-6) continue;
        const double s1 = -s / c, s0 = rho / c;
        if (!(s1 > flattest)) continue;
        return refineOnDisparities({s1, s0}, disparity, valid, RowEstimate::Median);
    }
    return std::nullopt;
}

/// Up to kPeaksPerRow densest disparities of each V-disparity row (local maxima of the row smoothed by
/// [1 2 1], at d >= 1: disparity 0 is the sky and the far field), with their smoothed counts.
struct RowPeak {
    int row;
    int disparity;
    float weight;
};
constexpr int kPeaksPerRow = 3;

std::vector<RowPeak> densestPerRow(const cv::Mat& vdisp) {
    std::vector<RowPeak> peaks;
    const int maxD = vdisp.cols - 1;
    std::vector<int> smooth(static_cast<std::size_t>(maxD + 1));
    for (int y = 0; y < vdisp.rows; ++y) {
        const int* row = vdisp.ptr<int>(y);
        for (int d = 1; d <= maxD; ++d) smooth[d] = row[d - 1] + 2 * row[d] + (d < maxD ? row[d + 1] : 0);
        RowPeak best[kPeaksPerRow] = {};
        for (int d = 1; d <= maxD; ++d) {
            const int c = smooth[d];
            // A few pixels are noise, not a surface: 8 of the smoothed count is about 2 pixels at one disparity.
            if (c < 8 || (d > 1 && smooth[d - 1] > c) || (d < maxD && smooth[d + 1] >= c)) continue;
            int k = kPeaksPerRow - 1;
            if (c <= best[k].weight) continue;
            while (k > 0 && best[k - 1].weight < c) {
                best[k] = best[k - 1];
                --k;
            }
            best[k] = {y, d, static_cast<float>(c)};
        }
        for (const RowPeak& b : best)
            if (b.weight > 0) peaks.push_back(b);
    }
    return peaks;
}

/// The ground seen nearest, from the lowest quarter of the rows with peaks (at least ground.min_rows of them):
/// a least-median-of-squares line through each row's densest disparity, over every pair of rows 4 or more apart.
/// A forward camera sees the ground nearest at the bottom of the image, whatever stands farther off: where walls or
/// facades hold most of the image (a room, a street) the whole-image votes follow them, and this line does not.
/// None when no pair rises (a wall or an obstacle fills the bottom rows).
struct NearestGround {
    RoadProfile line;
    int fromRow = 0;  ///< the first of the rows it was fitted to
};
std::optional<NearestGround> nearestGroundLine(const std::vector<RowPeak>& peaks, int minRows) {
    std::vector<cv::Point2d> points;  // (row, densest disparity), rows ascending
    for (std::size_t i = 0; i < peaks.size();) {
        RowPeak densest = peaks[i];
        for (; i < peaks.size() && peaks[i].row == densest.row; ++i)
            if (peaks[i].weight > densest.weight) densest = peaks[i];
        points.emplace_back(densest.row, densest.disparity);
    }
    const std::size_t keep = std::max(static_cast<std::size_t>(std::max(minRows, 2)), points.size() / 4);
    if (points.size() > keep) points.erase(points.begin(), points.end() - static_cast<std::ptrdiff_t>(keep));
    if (points.empty()) return std::nullopt;
    const int fromRow = static_cast<int>(points.front().x);
    // At most 64 rows (evenly spaced): the pairs grow with the square, and 64 rows fix a line well enough to refine.
    constexpr std::size_t kMaxPoints = 64;
    if (points.size() > kMaxPoints) {
        std::vector<cv::Point2d> spaced;
        for (std::size_t k = 0; k < kMaxPoints; ++k) spaced.push_back(points[k * points.size() / kMaxPoints]);
        points.swap(spaced);
    }
    std::optional<RoadProfile> best;
    double bestMedian = std::numeric_limits<double>::infinity();
    std::vector<double> residuals(points.size());
    const auto middle = residuals.begin() + static_cast<std::ptrdiff_t>(residuals.size() / 2);
    for (std::size_t i = 0; i < points.size(); ++i)
        for (std::size_t j = i + 1; j < points.size(); ++j) {
            if (points[j].x - points[i].x < 4) continue;
            const double s1 = (points[j].y - points[i].y) / (points[j].x - points[i].x);
            if (!(s1 > 0)) continue;
            const double s0 = points[i].y - s1 * points[i].x;
            // The median beats the best so far only when more than half the residuals lie below it: counting them
            // first skips the selection for most pairs (the same line wins).
            std::size_t below = 0;
            for (std::size_t k = 0; k < points.size(); ++k) {
                residuals[k] = std::abs(points[k].y - (s1 * points[k].x + s0));
                below += residuals[k] < bestMedian;
            }
            if (below <= residuals.size() / 2) continue;
            std::nth_element(residuals.begin(), middle, residuals.end());
            if (*middle < bestMedian) {
                bestMedian = *middle;
                best = RoadProfile{s1, s0};
            }
        }
    if (!best) return std::nullopt;
    return NearestGround{*best, fromRow};
}

/// The rows that support a line: those with one of their peaks within 1.5 px of it.
struct Support {
    int rows = 0, firstRow = -1, lastRow = -1;
};
Support supportOf(const std::vector<RowPeak>& peaks, const RoadProfile& line) {
    Support s;
    for (const RowPeak& peak : peaks)
        if (peak.row != s.lastRow && std::abs(peak.disparity - (line.s1 * peak.row + line.s0)) <= 1.5) {
            ++s.rows;
            if (s.firstRow < 0) s.firstRow = peak.row;
            s.lastRow = peak.row;
        }
    return s;
}

/// The lowest row holding a surface's worth of matched pixels (not the matcher's border, nor a self mask); -1 if none.
int lowestMatchedRow(const cv::Mat& valid) {
    const int enough = std::max(8, valid.cols / 64);
    for (int y = valid.rows - 1; y >= 0; --y)
        if (cv::countNonZero(valid.row(y)) >= enough) return y;
    return -1;
}

/// A forward camera that sees a ground sees it in its nearest rows, or something standing nearer (an obstacle, a hood
/// or landing gear without a self mask), never beyond it. In the rows from `fromRow` down to `toRow` a line is refuted
/// when the camera sees past it there, most of what matched lying farther than the line by more than 1.5 px, or when
/// those rows do not show it: of the rows that matched kRowMatchedShare of their pixels or more, fewer than
/// kGroundSeenRows hold kGroundSeenRowShare of their pixels on the line (within 1.5 px). Rows matched less say nothing
/// either way (a plain ground the matcher leaves unmatched), nor do rows that something standing nearer fills
/// (kNearerRowShare of their pixels matched, most of them nearer than the line); a few specks nearer than the line do
/// not fill a row. Over every accepted line of the shared sequences and the rendered clips (census and sgm), at least
/// 0.75 of the nearest rows showed the ground (the rendered street, sgm; KITTI 000005 with census 0.94), counted over
/// all of them. With the noisy sky's matches rejected (refine.flat_cost_share), lines through the groundless scene's
/// floating objects reached the nearest rows with nothing beyond them there to refute them (docs/quality.md).
constexpr double kRowMatchedShare = 0.01, kNearerRowShare = 0.25, kGroundSeenRows = 0.5, kGroundSeenRowShare = 0.05;

bool nearestRowsRefute(const RoadProfile& line, const cv::Mat& disparity, const cv::Mat& valid, int fromRow, int toRow) {
    long farther = 0, matchedInAll = 0;
    int judged = 0, shown = 0;
    for (int y = std::max(0, fromRow); y <= std::min(toRow, disparity.rows - 1); ++y) {
        const float ground = static_cast<float>(line.s1 * y + line.s0);
        const float beyond = static_cast<float>(line.s1 * y + line.s0 - 1.5);
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
        int matched = 0, on = 0, nearer = 0;
        for (int x = 0; x < disparity.cols; ++x) {
            if (!m[x]) continue;
            ++matched;
            farther += d[x] < beyond;
            on += std::abs(d[x] - ground) <= 1.5f;
            nearer += d[x] > ground + 1.5f;
        }
        matchedInAll += matched;
        if (matched < kRowMatchedShare * disparity.cols || (2 * nearer > matched && matched >= kNearerRowShare * disparity.cols)) continue;
        ++judged;
        shown += on >= kGroundSeenRowShare * disparity.cols;
    }
    const bool seenPast = matchedInAll > 0 && 2 * farther > matchedInAll;
    return seenPast || shown < kGroundSeenRows * judged;
}

/// The densest-disparity fit. Candidates: first the nearest ground's line (nearestGroundLine), then the heaviest
/// lines of the whole image: every row's peaks vote, weighted by their counts, for the lines d = s1 y + s0 through
/// them, with s1 on a geometric scale from max(T_s, half the flattest accepted slope) and the line's disparity at
/// the bottom row in 0.5 px bins (votes summed over neighbouring bins). Each is refined on the disparities (the
/// farthest surface of each row) and accepted when it is steeper than the highest camera allows, ground.min_rows rows
/// have a peak on it, its disparity grows by 4 px or more over them, and most of what matched in the nearest rows
/// (the lowest quarter the camera matched and every row below the support) is not beyond the line's ground, and those
/// rows show it (nearestRowsRefute); else the next.
std::optional<RoadProfile> fitByDensestDisparities(const cv::Mat& vdisp, const cv::Mat& disparity, const cv::Mat& valid, const GroundParams& p,
                                                   double flattest) {
    const int rows = vdisp.rows, maxD = vdisp.cols - 1;
    if (maxD < 2 || rows < 4) return std::nullopt;
    const std::vector<RowPeak> peaks = densestPerRow(vdisp);
    if (peaks.size() < static_cast<std::size_t>(p.minRows)) return std::nullopt;
    // Slopes from half the flattest accepted one (or T_s) up to one that spans the whole disparity range in a tenth
    // of the image. Flatter lines cannot refine into an accepted one (on KITTI 000005 the receding facades' lines,
    // slopes 0.02-0.07 against 0.13, refined within 0.01 of their start), and they took the candidates: with sgm's
    // subpixel unlocking the road fell to the seventeenth heaviest line and was lost.
    constexpr double kSlopeRatio = 1.02;
    const double minSlope = std::max({p.minSlope, 0.5 * flattest, 1e-3}), maxSlope = std::max(2 * minSlope, maxD / (0.1 * rows));
    const int slopes = static_cast<int>(std::ceil(std::log(maxSlope / minSlope) / std::log(kSlopeRatio))) + 1;
    // The bottom row's ground disparity may lie beyond the searched range (the near ground of a wide baseline).
    constexpr double kBinsPerPx = 2.0;
    const int bottomBins = static_cast<int>(4 * maxD * kBinsPerPx);
    cv::Mat votes(slopes, bottomBins, CV_32F, cv::Scalar(0));
    std::vector<double> slope(static_cast<std::size_t>(slopes));
    for (int i = 0; i < slopes; ++i) slope[static_cast<std::size_t>(i)] = minSlope * std::pow(kSlopeRatio, i);
    for (const RowPeak& peak : peaks) {
        const double below = rows - 1 - peak.row;
        for (int i = 0; i < slopes; ++i) {
            const int bin = static_cast<int>((peak.disparity + slope[static_cast<std::size_t>(i)] * below) * kBinsPerPx + 0.5);
            if (bin >= bottomBins) break;  // steeper slopes only move it further out
            votes.at<float>(i, bin) += peak.weight;
        }
    }
    // A line's votes spread over +-1 px of disparity and the neighbouring slopes.
    cv::Mat summed;
    cv::boxFilter(votes, summed, -1, {5, 3}, {-1, -1}, false, cv::BORDER_CONSTANT);
    // The heaviest line may be a facade (nearly constant disparity over many rows, refitted flatter than T_s):
    // then the next heaviest, away from it, is tried. On KITTI 000005 the first six were all the receding trees and
    // facades (refused as flatter than the highest camera allows); sixteen reach the road.
    constexpr int kCandidates = 16;
    constexpr double kMinSpanPx = 4.0;  // the ground's disparity grows over its rows; a wall's does not
    // The nearest ground's line is tried first (candidate -1), then the heaviest lines of the whole image.
    const std::optional<NearestGround> nearest = nearestGroundLine(peaks, p.minRows);
    constexpr double kNearestRowsShare = 0.25;  // of the image's rows: the nearest rows, where the ground must not be seen past
    const int lowestMatched = lowestMatchedRow(valid);
    for (int candidate = nearest ? -1 : 0; candidate < kCandidates; ++candidate) {
        RoadProfile start;
        if (candidate < 0) {
            start = nearest->line;
        } else {
            cv::Point best;
            double bestVotes = 0;
            cv::minMaxLoc(summed, nullptr, &bestVotes, nullptr, &best);
            if (!(bestVotes > 0)) return std::nullopt;
            summed(cv::Rect(best.x - 8, best.y - 8, 17, 17) & cv::Rect(0, 0, summed.cols, summed.rows)).setTo(0);
            const double s1 = slope[static_cast<std::size_t>(best.y)], bottom = best.x / kBinsPerPx;
            start = {s1, bottom - s1 * (rows - 1)};
        }
        // The nearest ground's line is refined on each row's farthest surface; the whole image's lines keep the
        // median: started from a wall's or an object's line, the farthest surface can lead onto an object's
        // underside (in RoadProfile.NoGroundGivesNoRoadClass one object ended 89 % road).
        RoadProfile fit = refineOnDisparities(start, disparity, valid, candidate < 0 ? RowEstimate::Farthest : RowEstimate::Median);
        Support support = supportOf(peaks, fit);
        // The nearest ground's line must still hold in the rows it came from: refined on each row's farthest surface it
        // can leave them for something standing on the ground (Karlsruhe frame 5 with sgm: 0.353 px/row refined onto a
        // car's underside at 0.237, supported on rows 128-168 of 391 only, and the waypoint said "rotate"). Then its
        // start stands.
        if (candidate < 0 && support.lastRow < nearest->fromRow) {
            fit = start;
            support = supportOf(peaks, start);
        }
        if (!(fit.s1 > flattest)) continue;
        if (support.rows < p.minRows || fit.s1 * (support.lastRow - support.firstRow) < kMinSpanPx) continue;
        // A forward camera sees the ground nearest at the bottom of what it matched, or down to where the ground
        // comes nearer than the search reaches (whichever row is higher), and nothing beyond the ground there. A
        // line is refused when most of what matched in those nearest rows (a quarter of the image's height up from
        // that row, and every row below the line's support) lies farther than its ground:
        // - in the sphere tests' groundless scene the lines through the objects' lowest rows ended at rows 145-192
        //   of 240 with the sky matched below; with a real camera's noise the sky's specks gave lines reaching the
        //   bottom rows, with 61-74 % of the nearest quarter's matches beyond them (and 2-17 % on them);
        // - the ground's lines on the shared sequences and the rendered clips leave at most 41 % beyond (KITTI
        //   000005, the near road's mismatches); one frame of the rendered room (census) at 67 % was a line off the
        //   floor, and the candidate after it classes 67 % of the floor road (0.2 % before).
        // Something nearer there (an obstacle, a hood or landing gear without a self mask) does not refuse a line.
        // Nor does a line pass where those rows hold almost nothing on it (nearestRowsRefute).
        // s1 > flattest >= 0 here.
        const int nearestRow = static_cast<int>(std::clamp((maxD - fit.s0) / fit.s1, -1.0, static_cast<double>(lowestMatched)));
        const int nearestRowsFrom = std::min(support.lastRow + 1, nearestRow - static_cast<int>(kNearestRowsShare * rows));
        if (nearestRowsRefute(fit, disparity, valid, nearestRowsFrom, nearestRow)) continue;
        return fit;
    }
    return std::nullopt;
}

/// The left image in grey levels of 255 (a 16-bit one in 255ths of 12 bits below 4096, as contrastOf counts them),
/// as float; empty without a usable image of `size`.
cv::Mat greyLevelsOf(const cv::Mat& gray, cv::Size size) {
    if (!usableGreyImage(gray, size)) return {};
    cv::Mat levels;
    gray.convertTo(levels, CV_32F, gray.depth() == CV_16U ? eightBitScaleOf(gray, 12) : 1.0);
    return levels;
}

/// Where an upright surface meets the ground the left image shows an edge, and below it the window carried the
/// surface's disparity a few rows onto the ground (census's 9 rows: 4), which the foot's extension then followed.
/// In each column's run of extended pixels, the strongest step between two rows of the left image (averaged over 5
/// columns against texture; at least kContactStep) among the run's last kContactRows rows is taken for the contact,
/// and the extended pixels from it down are road again. The rendered street and room: ground classed road 93.0 ->
/// 95.3 %, 92.9 -> 95.0 % (ideal camera), obstacle pixels classed obstacle 0.1 points fewer (docs/quality.md).
constexpr int kContactRows = 6;       // the window's half (4 rows) and the 2 rows the foot's tolerance adds below it
constexpr float kContactStep = 4.0f;  // grey levels: 3 times a 2-level sensor noise averaged over 5 columns
void giveTheGroundBelowTheContactBack(cv::Mat& classes, const cv::Mat& extended, const std::vector<char>& columnExtended,
                                      const cv::Mat& valid, const cv::Mat& levels) {
    cv::Mat smooth;
    cv::blur(levels, smooth, {5, 1});
    for (int x = 0; x < classes.cols; ++x)
        for (int y = 0; columnExtended[static_cast<std::size_t>(x)] && y < classes.rows;) {
            if (!extended.at<std::uint8_t>(y, x)) {
                ++y;
                continue;
            }
            // The run [y, end): extended pixels, and the unmatched ones between them.
            int end = y + 1;
            while (end < classes.rows &&
                   (extended.at<std::uint8_t>(end, x) ||
                    (!valid.at<std::uint8_t>(end, x) && end + 1 < classes.rows && extended.at<std::uint8_t>(end + 1, x))))
                ++end;
            // The contact lies between rows r - 1 and r.
            int contact = -1;
            float strongest = kContactStep;
            for (int r = std::max({y, 1, end - kContactRows}); r <= std::min(end, classes.rows - 1); ++r)
                if (const float step = std::abs(smooth.at<float>(r, x) - smooth.at<float>(r - 1, x)); step > strongest)
                    strongest = step, contact = r;
            if (contact >= 0)
                for (int r = contact; r < end; ++r)
                    if (extended.at<std::uint8_t>(r, x)) classes.at<std::uint8_t>(r, x) = kRoad;
            y = end;
        }
}

/// The height band calls the lowest part of an obstacle standing on the ground road (its foot is as high as the
/// ground). An upright surface keeps its disparity down a column while the ground's grows by s1 per row, so a
/// road pixel up to kMaxGapRows below an obstacle pixel of the same column, whose disparity differs from it by
/// less than half the ground's growth over the rows between them plus half the matching noise, is the same
/// surface and becomes obstacle: spheres and regions keep their extent down to the ground. The disparity compared
/// with stays that of the last pixel the height band called obstacle, so the growth cannot creep down the ground
/// row by row: below the foot it ends within 1/2 + noise / (2 s1) rows (on the safe side). With the left image the
/// rows below the surface's contact with the ground are given back to it (giveTheGroundBelowTheContactBack).
void extendUprightSurfacesToTheirFoot(cv::Mat& classes, const cv::Mat& disparity, const cv::Mat& valid, double s1, double noisePx,
                                      const cv::Mat& leftGray) {
    constexpr int kMaxGapRows = 8;
    const bool seen = usableGreyImage(leftGray, classes.size());
    cv::Mat extended;  // the pixels this step turned obstacle, where an image can tell where their surface ends
    if (seen) extended = cv::Mat::zeros(classes.size(), CV_8U);
    const int cols = classes.cols;
    std::vector<char> columnExtended(static_cast<std::size_t>(cols), 0);
    std::vector<int> lastRow(static_cast<std::size_t>(cols), -kMaxGapRows - 1);
    std::vector<float> lastDisparity(static_cast<std::size_t>(cols), 0.0f);
    const float halfGrowth = static_cast<float>(0.5 * s1), noise = static_cast<float>(0.5 * noisePx);
    for (int y = 0; y < classes.rows; ++y) {
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
        std::uint8_t* c = classes.ptr<std::uint8_t>(y);
        for (int x = 0; x < cols; ++x) {
            if (!m[x]) continue;
            const std::size_t i = static_cast<std::size_t>(x);
            if (c[x] == kObstacle) {
                lastRow[i] = y;
                lastDisparity[i] = d[x];
            } else if (c[x] == kRoad) {
                const int gap = y - lastRow[i];
                if (gap <= kMaxGapRows && std::abs(d[x] - lastDisparity[i]) < halfGrowth * static_cast<float>(gap) + noise) {
                    c[x] = kObstacle;
                    if (seen) extended.at<std::uint8_t>(y, x) = 255, columnExtended[i] = 1;
                    lastRow[i] = y;  // the surface goes on down; its disparity stays the band's obstacle pixel's
                }
            }
        }
    }
    // The image's levels only where something was extended (most frames of open ground have nothing to give back).
    if (seen && std::find(columnExtended.begin(), columnExtended.end(), 1) != columnExtended.end())
        giveTheGroundBelowTheContactBack(classes, extended, columnExtended, valid, greyLevelsOf(leftGray, classes.size()));
}

}  // namespace

double flattestGroundSlope(const GroundParams& p, double baselineM) {
    return baselineM > 0 && p.maxCameraHeightM > 0 ? std::max(p.minSlope, baselineM / p.maxCameraHeightM) : p.minSlope;
}

std::optional<RoadProfile> fitRoadProfile(const cv::Mat& vdisp, const cv::Mat& disparity, const cv::Mat& valid, const GroundParams& p,
                                          double baselineM) {
    const double flattest = flattestGroundSlope(p, baselineM);
    std::optional<RoadProfile> fit;
    switch (p.profileFit) {
        case ProfileFit::Densest: fit = fitByDensestDisparities(vdisp, disparity, valid, p, flattest); break;
        case ProfileFit::Hough: fit = fitByLeftmostEdges(vdisp, disparity, valid, p, flattest); break;
    }
    if (fit && p.fitRoll) *fit = fitRollingGround(*fit, disparity, valid, p.maxRollDeg);
    return fit;
}

double FuzzyRoadTable::membership(double a, int k, int sets, double max) {
    // Critical points c_k = k * max / (K - 1); triangles inside, shoulders (trapezoids) at both ends.
    const double step = max / (sets - 1);
    const double c = k * step;
    if (k == 0 && a <= c) return 1.0;
    if (k == sets - 1 && a >= c) return 1.0;
    return std::max(0.0, 1.0 - std::abs(a - c) / step);
}

double FuzzyRoadTable::infer(double a1, double a2, int sets, double a1Max, double a2Max) {
    // Rule (k2, k1), 1-based: IF a1 is A1_k1 AND a2 is A2_k2 THEN g is G^(K - (k1-1) - (k2-1)), clamped at G^1.
    // G^m: triangle centred at (m - 1) / (K - 1) with feet one step either side.
    std::vector<double> strength(static_cast<std::size_t>(sets), 0.0);  // per consequent set, max over its rules
    for (int k1 = 0; k1 < sets; ++k1) {
        const double m1 = membership(a1, k1, sets, a1Max);
        if (m1 <= 0) continue;
        for (int k2 = 0; k2 < sets; ++k2) {
            const double m2 = membership(a2, k2, sets, a2Max);
            if (m2 <= 0) continue;
            const int m = std::max(1, sets - k1 - k2);  // 1-based consequent index
            strength[static_cast<std::size_t>(m - 1)] = std::max(strength[static_cast<std::size_t>(m - 1)], std::min(m1, m2));
        }
    }
    // Centre of gravity of the aggregated (max of clipped triangles) output over [0, 1].
    constexpr int kSamples = 401;  // centre of gravity sampled every 1/400 (the table is built once per parameter set)
    const double step = 1.0 / (sets - 1);
    double num = 0, den = 0;
    for (int i = 0; i < kSamples; ++i) {
        const double g = static_cast<double>(i) / (kSamples - 1);
        double mu = 0;
        for (int m = 0; m < sets; ++m) {
            if (strength[static_cast<std::size_t>(m)] <= 0) continue;
            const double tri = std::max(0.0, 1.0 - std::abs(g - m * step) / step);
            mu = std::max(mu, std::min(tri, strength[static_cast<std::size_t>(m)]));
        }
        num += mu * g;
        den += mu;
    }
    return den > 0 ? num / den : 0.0;
}

void FuzzyRoadTable::build(const FuzzyParams& p, int a1Count, int height) {
    if (!m_table.empty() && height == m_height && m_table.cols == a1Count * kA1Steps && p.sets == m_params.sets && p.a1Max == m_params.a1Max &&
        p.a2Fraction == m_params.a2Fraction)
        return;
    m_params = p;
    m_height = height;
    m_table.create(height, a1Count * kA1Steps, CV_32F);
    const double a2Max = p.a2Fraction * height;
    // Beyond a1_K and a2_K only the shoulder sets fire, fully: the inference is constant there, so only the
    // corner up to them is inferred and the rest copies its last column and row (a rebuild on a slider
    // release stays in the milliseconds).
    const int cols = std::min(m_table.cols, static_cast<int>(std::ceil(p.a1Max * kA1Steps)) + 1);
    const int rows = std::min(height, static_cast<int>(std::ceil(a2Max)) + 1);
    for (int a2 = 0; a2 < rows; ++a2) {
        float* row = m_table.ptr<float>(a2);
        for (int i = 0; i < cols; ++i) row[i] = static_cast<float>(infer(static_cast<double>(i) / kA1Steps, a2, p.sets, p.a1Max, a2Max));
        std::fill(row + cols, row + m_table.cols, row[cols - 1]);
    }
    for (int a2 = rows; a2 < height; ++a2) m_table.row(rows - 1).copyTo(m_table.row(a2));
}

cv::Mat classify(const cv::Mat& disparity, const cv::Mat& valid, const std::optional<RoadProfile>& profile, const FuzzyRoadTable& table,
                 const FuzzyParams& fuzzy, double tOf) {
    cv::Mat classes(disparity.size(), CV_8U, cv::Scalar(kFree));
    const int h = disparity.rows;
    for (int y = 0; y < h; ++y) {
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
        std::uint8_t* c = classes.ptr<std::uint8_t>(y);
        // The profile's disparity at column 0 of this row, then s2 more per column (the roll term).
        const float line0 = profile ? static_cast<float>(profile->at(y, 0)) : 0.0f;
        const float roll = profile ? static_cast<float>(profile->s2) : 0.0f;
        const float tOfF = static_cast<float>(tOf);
        // Per row a float lookup: g(a1) for a1 in 1/kA1Steps px steps; road when it exceeds T_road.
        const float* g = table.table().ptr<float>(h - 1 - y);  // a2 = rows above the bottom row
        const int last = table.table().cols - 1;
        const float road = static_cast<float>(fuzzy.roadThreshold);
        for (int x = 0; x < disparity.cols; ++x) {
            if (!m[x] || !(d[x] >= tOfF)) continue;  // invalid or beyond z_f: free
            if (profile) {
                const float line = line0 + roll * static_cast<float>(x);
                const int i = std::min(last, static_cast<int>(std::abs(d[x] - line) * FuzzyRoadTable::kA1Steps + 0.5f));
                if (g[i] > road) {
                    c[x] = kRoad;
                    continue;
                }
            }
            c[x] = kObstacle;
        }
    }
    return classes;
}

cv::Mat classifyByHeight(const cv::Mat& disparity, const cv::Mat& valid, const std::optional<RoadProfile>& profile,
                         double baselineM, double tOf, const GroundParams& p, const cv::Mat& leftGray) {
    cv::Mat classes(disparity.size(), CV_8U, cv::Scalar(kFree));
    const float tOfF = static_cast<float>(tOf);
    // Height above the ground of pixel (y, x, d): at depth Z = f B / d the ground is in row
    // y_g = (d - s0 - s2 (x - x0)) / s1 (the roll term shifts it along the row), and
    // a row is Z / f = B / d metres there, so h = (y_g - y) B / d. Road when -road below - noise <= h <= road height
    // + noise, the noise term being the height a disparity error of sigma px makes: (B / s1) sigma / d. Multiplied
    // through by d (> 0), no division per pixel: -(road below d + (B / s1) sigma) <= (y_g - y) B <= road height d +
    // (B / s1) sigma.
    const bool haveProfile = profile && profile->s1 > 0;
    const float invSlope = haveProfile ? static_cast<float>(1.0 / profile->s1) : 0.0f;
    const float s0 = haveProfile ? static_cast<float>(profile->at(0, 0)) : 0.0f;  // the ground's disparity at row 0, column 0
    const float roll = haveProfile ? static_cast<float>(profile->s2) : 0.0f;
    const float b = static_cast<float>(baselineM);
    const float roadHeight = static_cast<float>(p.roadHeightM), roadBelow = static_cast<float>(p.roadBelowM);
    const float noise = haveProfile ? static_cast<float>(baselineM / profile->s1 * p.disparityNoisePx) : 0.0f;
    for (int y = 0; y < disparity.rows; ++y) {
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
        std::uint8_t* c = classes.ptr<std::uint8_t>(y);
        const float row = static_cast<float>(y);
        for (int x = 0; x < disparity.cols; ++x) {
            if (!m[x] || !(d[x] >= tOfF) || !(d[x] > 0)) continue;  // invalid or beyond z_f: free
            if (haveProfile) {
                const float groundRow = (d[x] - s0 - roll * static_cast<float>(x)) * invSlope;
                const float heightTimesD = (groundRow - row) * b;
                if (heightTimesD <= roadHeight * d[x] + noise && -heightTimesD <= roadBelow * d[x] + noise) {
                    c[x] = kRoad;
                    continue;
                }
            }
            c[x] = kObstacle;
        }
    }
    if (haveProfile) extendUprightSurfacesToTheirFoot(classes, disparity, valid, profile->s1, p.disparityNoisePx, leftGray);
    return classes;
}

double heightAboveGround(const RoadProfile& profile, double row, double column, double disparity, double baselineM) {
    if (!(disparity > 0) || !(profile.s1 > 0)) return std::numeric_limits<double>::quiet_NaN();
    return ((disparity - profile.at(0, column)) / profile.s1 - row) * baselineM / disparity;
}

bool withinRoadBand(const RoadProfile& profile, double row, double column, double disparity, double baselineM,
                    const GroundParams& p) {
    const double h = heightAboveGround(profile, row, column, disparity, baselineM);
    if (!std::isfinite(h)) return false;
    const double noise = baselineM / profile.s1 * p.disparityNoisePx / disparity;
    return h <= p.roadHeightM + noise && -h <= p.roadBelowM + noise;
}

}  // namespace parallax::ground
