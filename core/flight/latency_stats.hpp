#pragma once
/// Percentiles of a latency series (ms), by nearest rank: what `fly` reports as glass-to-MAVLink latency.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace parallax::flight {

class LatencyStats {
public:
    void add(double ms) {
        if (std::isfinite(ms)) m_samples.push_back(ms);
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

private:
    std::vector<double> m_samples;
};

}  // namespace parallax::flight
