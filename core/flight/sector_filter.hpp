#pragma once
/// SectorFilter: steadies the 72 OBSTACLE_DISTANCE readings over time before they reach the flight controller.
/// Per sector, over the last k + h frames, it reports the k-th nearest reading, ordering a distance before
/// "unknown" before "free". That one rule gives:
///   - confirmation: a nearer obstacle is reported once k frames saw it that near (a one-frame ghost never is,
///     for k >= 2); it adds at most k - 1 frames of delay;
///   - hold: a sector whose obstacle is gone keeps its distance for h frames and is free at the (h+1)-th frame
///     without it; a receding obstacle's distance follows within h frames;
///   - freeness is never held: a sector reads free only once more than h of the window's frames read free, so
///     "unknown" (the camera blind there) is never turned into free by an old frame.
/// Worst-case added delay: k - 1 frames for a new obstacle, h frames before a sector clears. k = 1, h = 0 is off.
#include <cstdint>
#include <deque>

#include "base/frame_sequence.hpp"
#include "ground/regions.hpp"

namespace parallax::flight {

class SectorFilter {
public:
    SectorFilter(int confirmFrames, int holdFrames);

    /// Filters one frame's sectors (distances <= maxDistanceCm, maxDistanceCm + 1 = free, kSectorUnknown). A seek,
    /// loop or time gap (FrameSequence) starts the window again; the same frame again replaces the newest entry.
    ground::SectorsCm apply(const ground::SectorsCm& raw, std::uint16_t maxDistanceCm, std::int64_t frameIndex, double timestampS);
    void reset();

    int confirmFrames() const { return m_confirm; }
    int holdFrames() const { return m_hold; }

private:
    int m_confirm, m_hold;
    std::deque<ground::SectorsCm> m_window;  ///< newest last
    std::uint16_t m_maxDistanceCm = 0;
    FrameSequence m_sequence;
};

}  // namespace parallax::flight
