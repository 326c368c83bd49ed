#pragma once
/// PacedSource: replays a recording at its frame times, as the camera delivered it. Without it a clip runs as
/// fast as the CPU goes (hundreds of frames a second), and a flight controller on the bench sees a message rate
/// no camera gives. Live sources are passed through unchanged: they pace themselves.
#include "base/cancel.hpp"
#include "capture/stereo_source.hpp"

namespace parallax::capture {

class PacedSource : public StereoSource {
public:
    /// `inner` must outlive this.
    explicit PacedSource(StereoSource& inner) : m_inner(inner) {}

    /// Frame N is returned no earlier than (first read) + (t_N - t_first) on the steady clock, and that moment is
    /// its capture time. Frame times that go backwards or jump by more than kMaxGapS (a loop, a seek, a recording
    /// resumed after a pause) start the schedule again at that frame instead of waiting; the wait ends early on the
    /// process's cancellation. A frame read more than kMaxLateS after it was due moves the schedule to now.
    Result<std::optional<StereoFrame>> read() override;
    Status seek(std::int64_t index) override;
    const SourceInfo& info() const override { return m_inner.info(); }

    static constexpr double kMaxGapS = 2.0;
    static constexpr double kMaxLateS = 0.25;

private:
    StereoSource& m_inner;
    bool m_anchored = false;
    double m_anchorTimestampS = 0;
    std::int64_t m_anchorNs = 0;
    double m_lastTimestampS = 0;
};

}  // namespace parallax::capture
