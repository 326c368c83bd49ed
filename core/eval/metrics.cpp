#include "eval/metrics.hpp"

#include <cmath>
#include <stdexcept>
#include <nlohmann/json.hpp>

namespace parallax::eval {

Metrics evaluate(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask, double delta) {
    // Rows are read through raw pointers: a map of another size would be read past its end.
    if (disparity.size() != gt.size() || (!mask.empty() && (mask.size() != gt.size() || mask.type() != CV_8UC1)))
        throw std::invalid_argument("eval::evaluate: disparity, ground truth and mask must have one size (mask 8-bit)");
    Metrics m;
    m.bmpreDelta = delta;
    m.hasNonOccluded = !mask.empty();
    std::array<long long, 4> bad{}, badNoc{};
    long long nocPixels = 0;
    double absSum = 0, sqSum = 0, absRel = 0, sqRel = 0, logSq = 0;
    long long d1 = 0, d2 = 0, d3 = 0, depthPixels = 0;
    for (int y = 0; y < gt.rows; ++y) {
        const float* g = gt.ptr<float>(y);
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* k = m.hasNonOccluded ? mask.ptr<std::uint8_t>(y) : nullptr;
        for (int x = 0; x < gt.cols; ++x) {
            if (!std::isfinite(g[x])) continue;
            ++m.gtPixels;
            const bool noc = k && k[x] != 0;
            if (noc) ++nocPixels;
            const bool valid = std::isfinite(d[x]);
            const double err = valid ? std::abs(static_cast<double>(d[x]) - g[x]) : HUGE_VAL;
            for (std::size_t t = 0; t < kBadThresholds.size(); ++t) {
                if (err > kBadThresholds[t]) {
                    ++bad[t];
                    if (noc) ++badNoc[t];
                }
            }
            if (!valid) continue;
            ++m.validPixels;
            absSum += err;
            sqSum += err * err;
            if (err > delta && g[x] > 0) m.bmpre += err / g[x];
            if (g[x] > 0 && d[x] > 0) {
                const double z = 1.0 / d[x], zt = 1.0 / g[x];
                absRel += std::abs(z - zt) / zt;
                sqRel += (z - zt) * (z - zt) / zt;
                logSq += std::pow(std::log(z) - std::log(zt), 2);
                const double ratio = std::max(z / zt, zt / z);
                d1 += ratio < 1.25;
                d2 += ratio < 1.25 * 1.25;
                d3 += ratio < 1.25 * 1.25 * 1.25;
                ++depthPixels;
            }
        }
    }
    if (m.gtPixels > 0) {
        m.density = static_cast<double>(m.validPixels) / m.gtPixels;
        m.invalid = 1.0 - m.density;
        for (std::size_t t = 0; t < bad.size(); ++t) m.bad[t] = static_cast<double>(bad[t]) / m.gtPixels;
    }
    if (nocPixels > 0)
        for (std::size_t t = 0; t < bad.size(); ++t) m.badNonOccluded[t] = static_cast<double>(badNoc[t]) / nocPixels;
    if (m.validPixels > 0) {
        m.mae = absSum / m.validPixels;
        m.rmse = std::sqrt(sqSum / m.validPixels);
        m.bmprePerPixel = m.bmpre / m.validPixels;
    }
    if (depthPixels > 0) {
        const double n = static_cast<double>(depthPixels);
        m.absRel = absRel / n;
        m.sqRel = sqRel / n;
        m.rmseLog = std::sqrt(logSq / n);
        m.delta1 = d1 / n;
        m.delta2 = d2 / n;
        m.delta3 = d3 / n;
    }
    return m;
}

std::string toJson(const Metrics& m) {
    nlohmann::json j = {{"gt_pixels", m.gtPixels},   {"valid_pixels", m.validPixels}, {"density", m.density},
                        {"invalid", m.invalid},      {"bad_0_5", m.bad[0]},           {"bad_1", m.bad[1]},
                        {"bad_2", m.bad[2]},         {"bad_4", m.bad[3]},             {"bmpre_delta", m.bmpreDelta},
                        {"bmpre", m.bmpre},          {"bmpre_per_pixel", m.bmprePerPixel},
                        {"mae", m.mae},              {"rmse", m.rmse},                {"abs_rel", m.absRel},
                        {"sq_rel", m.sqRel},         {"rmse_log", m.rmseLog},         {"delta_1_25", m.delta1},
                        {"delta_1_25_2", m.delta2},  {"delta_1_25_3", m.delta3}};
    if (m.hasNonOccluded)
        j["non_occluded"] = {{"bad_0_5", m.badNonOccluded[0]}, {"bad_1", m.badNonOccluded[1]}, {"bad_2", m.badNonOccluded[2]},
                             {"bad_4", m.badNonOccluded[3]}};
    return j.dump();
}

LeftRightConsistency leftRightConsistency(const cv::Mat& leftPx, const cv::Mat& mirroredRightPx, double tolerancePx) {
    CV_Assert(leftPx.type() == CV_32FC1 && mirroredRightPx.type() == CV_32FC1 && leftPx.size() == mirroredRightPx.size());
    LeftRightConsistency out;
    const int w = leftPx.cols;
    for (int y = 0; y < leftPx.rows; ++y) {
        const float* dl = leftPx.ptr<float>(y);
        const float* dm = mirroredRightPx.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            const float d = dl[x];
            if (!std::isfinite(d)) continue;
            const int xr = static_cast<int>(std::lround(x - d));
            if (xr < 0 || xr >= w) continue;
            ++out.checked;
            const float dr = dm[w - 1 - xr];
            out.consistent += std::isfinite(dr) && std::abs(dr - d) <= tolerancePx;
        }
    }
    return out;
}

}  // namespace parallax::eval
