#include "capture/memory_source.hpp"

namespace parallax::capture {

MemorySource::MemorySource(std::vector<StereoFrame> frames, double fps, bool live) : m_frames(std::move(frames)) {
    m_info.uri = "memory:";
    m_info.description = "frames in memory";
    m_info.frameCount = static_cast<std::int64_t>(m_frames.size());
    m_info.fps = fps;
    m_info.live = live;
    m_info.seekable = true;
    if (!m_frames.empty()) m_info.size = m_frames.front().left.size();
    for (std::size_t i = 0; i < m_frames.size(); ++i) {
        m_frames[i].index = static_cast<std::int64_t>(i);
        m_frames[i].timestampS = fps > 0 ? static_cast<double>(i) / fps : 0.0;
    }
}

Result<std::optional<StereoFrame>> MemorySource::read() {
    if (m_next >= m_frames.size()) return std::optional<StereoFrame>{};
    const StereoFrame& f = m_frames[m_next++];
    // Shallow copies: the pipeline never writes into its input images.
    return std::optional<StereoFrame>(f);
}

Status MemorySource::seek(std::int64_t index) {
    if (index < 0 || index >= static_cast<std::int64_t>(m_frames.size())) return Status::error("memory: frame " + std::to_string(index) + " out of range");
    m_next = static_cast<std::size_t>(index);
    return Status::ok();
}

}  // namespace parallax::capture
