#pragma once
/// A source over frames already in memory (benchmarks, tests, frames handed over by an application).
#include <vector>

#include "capture/stereo_source.hpp"

namespace parallax::capture {

class MemorySource : public StereoSource {
public:
    /// fps sets the timestamps (index / fps); live makes the engine treat it like a camera (drop policy).
    MemorySource(std::vector<StereoFrame> frames, double fps, bool live = false);
    Result<std::optional<StereoFrame>> read() override;
    Status seek(std::int64_t index) override;
    const SourceInfo& info() const override { return m_info; }

private:
    std::vector<StereoFrame> m_frames;
    SourceInfo m_info;
    std::size_t m_next = 0;
};

}  // namespace parallax::capture
