#include "eval/obstacle_score.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace parallax::eval {

FrameMatch matchFrame(const std::vector<TrueObstacle>& truth, const std::vector<Detection>& detections, double lookaheadM) {
    FrameMatch m;
    m.detections = static_cast<int>(detections.size());
    std::vector<bool> mustFind(truth.size());
    for (std::size_t t = 0; t < truth.size(); ++t) {
        mustFind[t] = truth[t].seenWhole && truth[t].farthestM < lookaheadM;
        if (mustFind[t]) {
            ++m.toFind;
            m.toFindIds.push_back(truth[t].id);
        }
    }
    // Overlapping pairs, nearest first.
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
    std::vector<bool> overlapsAny(detections.size(), false);
    for (std::size_t d = 0; d < detections.size(); ++d)
        for (std::size_t t = 0; t < truth.size(); ++t) {
            const double distance = cv::norm(detections[d].centerM - truth[t].centerM);
            if (distance <= detections[d].radiusM + truth[t].radiusM) {
                pairs.emplace_back(distance, d, t);
                overlapsAny[d] = true;
            }
        }
    std::sort(pairs.begin(), pairs.end());
    std::vector<bool> detectionTaken(detections.size(), false), truthTaken(truth.size(), false);
    for (const auto& [distance, d, t] : pairs) {
        if (detectionTaken[d] || truthTaken[t]) continue;
        detectionTaken[d] = truthTaken[t] = true;
        if (!mustFind[t]) continue;  // matched an obstacle it did not have to find yet: fine, not counted
        ++m.found;
        m.foundIds.push_back(truth[t].id);
        const double range = std::max(1e-6, cv::norm(truth[t].centerM));
        m.centreErrorShare.push_back(distance / range);
        m.radiusErrorShare.push_back(std::abs(detections[d].radiusM - truth[t].radiusM) / range);
    }
    for (std::size_t d = 0; d < detections.size(); ++d) m.falseDetections += !overlapsAny[d];
    return m;
}

void FirstDetections::add(const FrameMatch& m, double timestampS) {
    for (int id : m.toFindIds) m_enteredS.emplace(id, timestampS);  // keeps the first
    for (int id : m.foundIds)
        if (m_enteredS.count(id)) m_foundS.emplace(id, timestampS);
}

Percentiles FirstDetections::delaysS() const {
    Percentiles p;
    for (const auto& [id, found] : m_foundS) p.add(found - m_enteredS.at(id));
    return p;
}

int FirstDetections::neverFound() const {
    int n = 0;
    for (const auto& [id, entered] : m_enteredS) n += !m_foundS.count(id);
    return n;
}

void SectorComparison::add(const std::array<std::uint16_t, 72>& matcherCm, const std::array<std::uint16_t, 72>& truthCm,
                           std::uint16_t maxDistanceCm) {
    constexpr std::uint16_t kUnknown = 0xFFFF;
    for (std::size_t s = 0; s < truthCm.size(); ++s) {
        const std::uint16_t truth = truthCm[s], matcher = matcherCm[s];
        if (truth == kUnknown) continue;  // outside the field of view (or blind in the truth too)
        ++covered;
        const bool truthBlocked = truth <= maxDistanceCm;
        this->truthBlocked += truthBlocked;
        if (matcher == kUnknown) {
            ++unknown;
            missed += truthBlocked;  // an obstacle the flight controller is not told of
            continue;
        }
        const bool matcherBlocked = matcher <= maxDistanceCm;
        if (truthBlocked && !matcherBlocked) ++missed;
        if (truthBlocked || matcherBlocked)
            errorM.add(std::abs(std::min(matcher, maxDistanceCm) - std::min(truth, maxDistanceCm)) / 100.0);
    }
}

}  // namespace parallax::eval
