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
            const int i = static_cast<int>(std::lround(d[x]));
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
            const int i = static_cast<int>(std::lround(d[x]));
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
    cv::HoughLines(leftmost, lines, 1, CV_PI / 720, p.houghVotes);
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
        std::vector<float> near;
        for (const double band : {2.0, 1.0}) {
            double sw = 0, sy = 0, sx = 0, syy = 0, sxy = 0;
            for (int y = 0; y < disparity.rows; ++y) {
                const double expected = fit.s1 * y + fit.s0;
                if (expected < 1) continue;
                const float* d = disparity.ptr<float>(y);
                const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
                near.clear();
                for (int x = 0; x < disparity.cols; ++x)
                    if (m[x] && std::abs(d[x] - expected) <= band) near.push_back(d[x]);
                if (near.size() < 3) continue;
                std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(near.size() / 2), near.end());
                const double w = static_cast<double>(near.size()), median = near[near.size() / 2];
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
    for (int a2 = 0; a2 < height; ++a2)
        for (int i = 0; i < m_table.cols; ++i)
            m_table.at<float>(a2, i) = static_cast<float>(infer(static_cast<double>(i) / kA1Steps, a2, p.sets, p.a1Max, a2Max));
}

cv::Mat classify(const cv::Mat& disparity, const cv::Mat& valid, const std::optional<RoadProfile>& profile, const FuzzyRoadTable& table,
                 const FuzzyParams& fuzzy, double tOf) {
    cv::Mat classes(disparity.size(), CV_8U, cv::Scalar(kFree));
    const int h = disparity.rows;
    for (int y = 0; y < h; ++y) {
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* m = valid.ptr<std::uint8_t>(y);
        std::uint8_t* c = classes.ptr<std::uint8_t>(y);
        const double line = profile ? profile->s1 * y + profile->s0 : 0.0;
        const int a2 = h - 1 - y;  // rows above the bottom row
        for (int x = 0; x < disparity.cols; ++x) {
            if (!m[x] || !(d[x] >= tOf)) continue;  // invalid or beyond z_f: free
            if (profile) {
                if (table.g(std::abs(d[x] - line), a2) > fuzzy.roadThreshold) {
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
