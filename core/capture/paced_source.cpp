#include "capture/paced_source.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

namespace parallax::capture {

Result<std::optional<StereoFrame>> PacedSource::read() {
    auto f = m_inner.read();
    if (!f || !f->has_value() || m_inner.info().live) return f;
    StereoFrame& frame = **f;
    const double t = frame.timestampS;
    if (!m_anchored || t < m_lastTimestampS || t - m_lastTimestampS > kMaxGapS) {
        m_anchored = true;
        m_anchorTimestampS = t;
        m_anchorNs = steadyNowNs();
    }
    m_lastTimestampS = t;
    std::int64_t dueNs = m_anchorNs + std::llround((t - m_anchorTimestampS) * 1e9);
    if (const std::int64_t now = steadyNowNs(); now - dueNs > static_cast<std::int64_t>(kMaxLateS * 1e9)) {
        // The processing cannot keep up: the schedule slips, as a camera would drop frames, instead of counting an
        // ever-growing backlog as latency.
        m_anchorTimestampS = t;
        m_anchorNs = dueNs = now;
    }
    for (std::int64_t now = steadyNowNs(); now < dueNs && !cancel::requested(); now = steadyNowNs())
        std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<std::int64_t>(dueNs - now, cancel::kPollMs * 1'000'000LL)));
    // A frame read a little late (a slow disk, a busy CPU) was captured when it was due: the lateness is latency.
    frame.captureNs = std::min(dueNs, steadyNowNs());  // a wait ended early by cancellation is not in the future
    return f;
}

Status PacedSource::seek(std::int64_t index) {
    m_anchored = false;
    return m_inner.seek(index);
}

}  // namespace parallax::capture
