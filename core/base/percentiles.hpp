#pragma once
/// Percentiles of a series by nearest rank (latencies, errors): NaN samples are not counted.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace parallax {

class Percentiles {
public:
    void add(double v) {
        if (std::isfinite(v)) m_samples.push_back(v);
    }
    std::size_t count() const { return m_samples.size(); }
    /// The p-th percentile (0..100); NaN when empty.
    double percentile(double p) const {
        if (m_samples.empty()) return NAN;
        std::vector<double> sorted = m_samples;
        std::sort(sorted.begin(), sorted.end());
        const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(sorted.size())));
        return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
    }
    double median() const { return percentile(50); }
    double mean() const {
        if (m_samples.empty()) return NAN;
        double sum = 0;
        for (double v : m_samples) sum += v;
        return sum / static_cast<double>(m_samples.size());
    }

private:
    std::vector<double> m_samples;
};

}  // namespace parallax
