#pragma once
/// FrameSequence: tells a temporal filter whether a frame continues the sequence it has seen, repeats its last
/// frame, or starts a new one (a seek, a loop back to the start, or a gap in time): history from another part of
/// a clip must not confirm or hold anything in this one.
#include <cstdint>

namespace parallax {

class FrameSequence {
public:
    enum class Step { Next, Same, Restart };
    static constexpr double kMaxGapS = 1.0;

    /// A frame whose index and time equal the last one's is the same frame again (a paused view recomputed); an
    /// index or time that does not move forward, or a time jump over kMaxGapS, restarts. Dropped frames (an index
    /// jump within the gap) continue.
    Step advance(std::int64_t frameIndex, double timestampS) {
        Step step = Step::Next;
        if (!m_started) step = Step::Restart;
        else if (frameIndex == m_lastIndex && timestampS == m_lastTimeS) step = Step::Same;
        else if (frameIndex <= m_lastIndex || !(timestampS > m_lastTimeS) || timestampS - m_lastTimeS > kMaxGapS) step = Step::Restart;
        m_started = true;
        m_lastIndex = frameIndex;
        m_lastTimeS = timestampS;
        return step;
    }
    void reset() { m_started = false; }

private:
    bool m_started = false;
    std::int64_t m_lastIndex = -1;
    double m_lastTimeS = 0;
};

}  // namespace parallax
