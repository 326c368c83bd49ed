#include "ground/ground.hpp"

#include <algorithm>
#include <cmath>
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

std::optional<RoadProfile> fitRoadProfile(const cv::Mat& vdisp, const cv::Mat& disparity, const cv::Mat& valid, const GroundParams& p) {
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
        if (!(s1 > p.minSlope)) continue;
        // Refine on the disparities themselves: per row, the median disparity of the pixels near the line
        // (robust to an obstacle standing in the row), then a least-squares line through those weighted by
        // their counts; twice, the second time in a narrower band. Removes the Hough quantisation and the
        // half-line offset of the leftmost edge.
        RoadProfile fit{s1, s0};
        // Per-row median from a histogram of 1/32 px bins over the band (cheaper than sorting the row).
        constexpr float kBinsPerPx = 32.0f;
        std::vector<int> histogram;
        for (const double band : {2.0, 1.0}) {
            histogram.assign(static_cast<std::size_t>(2 * band * kBinsPerPx) + 1, 0);
            double sw = 0, sy = 0, sx = 0, syy = 0, sxy = 0;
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
                int bin = 0;
                for (int seen = histogram[0]; 2 * seen <= count; seen += histogram[static_cast<std::size_t>(++bin)]) {}
                const double w = count, median = lo + bin / kBinsPerPx;
                sw += w;
                sy += w * y;
                sx += w * median;
                syy += w * y * y;
                sxy += w * y * median;
            }
            const double det = sw * syy - sy * sy;
            if (sw < 10 || std::abs(det) < 1e-9) break;
            const double r1 = (sw * sxy - sy * sx) / det;
            fit = {r1, (sx - r1 * sy) / sw};
        }
        return fit;
    }
    return std::nullopt;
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
        const float line = profile ? static_cast<float>(profile->s1 * y + profile->s0) : 0.0f;
        const float tOfF = static_cast<float>(tOf);
        // Per row a float lookup: g(a1) for a1 in 1/kA1Steps px steps; road when it exceeds T_road.
        const float* g = table.table().ptr<float>(h - 1 - y);  // a2 = rows above the bottom row
        const int last = table.table().cols - 1;
        const float road = static_cast<float>(fuzzy.roadThreshold);
        for (int x = 0; x < disparity.cols; ++x) {
            if (!m[x] || !(d[x] >= tOfF)) continue;  // invalid or beyond z_f: free
            if (profile) {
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

}  // namespace parallax::ground
