#pragma once
/// LinkMonitor: what a flight controller received, decoded from the bytes on a link or in a .tlog: message rates,
/// the latest sectors and 3D obstacles, heartbeats, the inputs (range, speed) and errors. `parallax-cli mavlink
/// listen` prints it; the same code serves any view of "what the flight controller gets".
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mavlink/mavlink.hpp"
#include "mavlink/tlog.hpp"

namespace parallax::flight {

class LinkMonitor {
public:
    /// One frame that arrived at timeS (seconds, any clock that moves forward).
    void add(const mavlink::Frame& f, double timeS);
    /// The parser's counts of frames it skipped: a bad CRC, an unknown message id.
    void setParserCounts(std::uint64_t badCrc, std::uint64_t unknown) {
        m_badCrc = badCrc;
        m_unknown = unknown;
    }

    struct Rate {
        std::string name;
        std::uint64_t count = 0;  ///< since the start
        double perSecond = 0;     ///< over the last kRateWindowS (0 with fewer than two)
    };
    static constexpr double kRateWindowS = 5.0;
    std::vector<Rate> rates() const;

    const std::optional<mavlink::ObstacleDistance>& sectors() const { return m_sectors; }
    /// The latest scan of 3D obstacles (the points of the newest time_boot_ms), without the empty-scan marker.
    const std::vector<mavlink::ObstacleDistance3d>& obstacles3d() const { return m_scan; }
    std::uint64_t heartbeats() const { return m_heartbeats; }
    /// Seconds since the last heartbeat at nowS; NaN when none came.
    double heartbeatAgeS(double nowS) const;
    std::uint64_t badCrc() const { return m_badCrc; }
    std::uint64_t unknown() const { return m_unknown; }
    const std::optional<mavlink::DistanceSensor>& distanceSensor() const { return m_range; }
    const std::optional<mavlink::VfrHud>& vfrHud() const { return m_hud; }
    const std::optional<mavlink::LocalPositionNed>& localPosition() const { return m_position; }

    /// A report for people: rates, heartbeat, sectors (with a text polar plot unless withPlot is false), 3D obstacles,
    /// inputs, errors.
    std::string report(double nowS, bool withPlot = true) const;

private:
    std::map<std::uint32_t, std::uint64_t> m_counts;
    std::map<std::uint32_t, std::deque<double>> m_arrivals;
    std::optional<mavlink::ObstacleDistance> m_sectors;
    std::vector<mavlink::ObstacleDistance3d> m_scan;
    std::uint32_t m_scanTimeMs = 0;
    std::uint64_t m_heartbeats = 0;
    std::optional<double> m_lastHeartbeatS;
    std::optional<mavlink::DistanceSensor> m_range;
    std::optional<mavlink::VfrHud> m_hud;
    std::optional<mavlink::LocalPositionNed> m_position;
    std::uint64_t m_badCrc = 0, m_unknown = 0;
};

/// What the first `count` records of a .tlog amount to at the flight controller, arrival times counted from the first
/// record; lastTimeS, when given, receives the time of the last one taken.
LinkMonitor replayTlog(const std::vector<mavlink::TlogRecord>& records, std::size_t count, double* lastTimeS = nullptr);

/// The 72 sectors seen from above, nose up: 'o' an obstacle at its distance (the rim is max_distance), '.' free
/// (drawn on the rim), nothing where unknown; '^' the vehicle. Two characters per unit across, one down.
std::string polarPlot(const mavlink::ObstacleDistance& m, int radiusRows = 8);

/// The name of a message id Parallax knows ("OBSTACLE_DISTANCE"), or its number.
std::string messageName(std::uint32_t id);

}  // namespace parallax::flight
