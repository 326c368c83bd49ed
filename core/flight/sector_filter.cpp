#include "flight/sector_filter.hpp"

#include <algorithm>
#include <array>

namespace parallax::flight {
namespace {

/// The filter's order: every distance, then unknown, then free.
constexpr std::uint32_t kUnknownRank = 0x10000, kFreeRank = 0x10001;

std::uint32_t rank(std::uint16_t cm, std::uint16_t maxDistanceCm) {
    if (cm == ground::kSectorUnknown) return kUnknownRank;
    if (cm > maxDistanceCm) return kFreeRank;
    return cm;
}

}  // namespace

SectorFilter::SectorFilter(int confirmFrames, int holdFrames) : m_confirm(std::max(1, confirmFrames)), m_hold(std::max(0, holdFrames)) {}

void SectorFilter::reset() {
    m_window.clear();
    m_sequence.reset();
}

ground::SectorsCm SectorFilter::apply(const ground::SectorsCm& raw, std::uint16_t maxDistanceCm, std::int64_t frameIndex, double timestampS) {
    const FrameSequence::Step step = m_sequence.advance(frameIndex, timestampS);
    if (step == FrameSequence::Step::Restart || maxDistanceCm != m_maxDistanceCm) m_window.clear();
    m_maxDistanceCm = maxDistanceCm;
    if (step == FrameSequence::Step::Same && !m_window.empty()) m_window.back() = raw;
    else m_window.push_back(raw);
    while (m_window.size() > static_cast<std::size_t>(m_confirm + m_hold)) m_window.pop_front();

    ground::SectorsCm out;
    const std::size_t k = static_cast<std::size_t>(m_confirm);
    if (m_window.size() < k) {  // fewer frames than confirmation needs: nothing is known yet
        out.fill(ground::kSectorUnknown);
        return out;
    }
    std::array<std::uint32_t, 64> ranks{};  // k + h <= 60 (the registry's ranges)
    const std::size_t n = std::min(m_window.size(), ranks.size());
    for (std::size_t s = 0; s < out.size(); ++s) {
        for (std::size_t i = 0; i < n; ++i) ranks[i] = rank(m_window[m_window.size() - 1 - i][s], maxDistanceCm);
        std::nth_element(ranks.begin(), ranks.begin() + static_cast<std::ptrdiff_t>(k - 1), ranks.begin() + static_cast<std::ptrdiff_t>(n));
        const std::uint32_t r = ranks[k - 1];
        out[s] = r == kUnknownRank ? ground::kSectorUnknown : r == kFreeRank ? static_cast<std::uint16_t>(maxDistanceCm + 1) : static_cast<std::uint16_t>(r);
    }
    return out;
}

}  // namespace parallax::flight
