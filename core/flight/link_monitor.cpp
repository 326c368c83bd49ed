#include "flight/link_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace parallax::flight {

std::string messageName(std::uint32_t id) {
    switch (id) {
        case mavlink::kHeartbeatId: return "HEARTBEAT";
        case mavlink::kLocalPositionNedId: return "LOCAL_POSITION_NED";
        case mavlink::kVfrHudId: return "VFR_HUD";
        case mavlink::kDistanceSensorId: return "DISTANCE_SENSOR";
        case mavlink::kObstacleDistanceId: return "OBSTACLE_DISTANCE";
        case mavlink::kObstacleDistance3dId: return "OBSTACLE_DISTANCE_3D";
        default: return "message " + std::to_string(id);
    }
}

void LinkMonitor::add(const mavlink::Frame& f, double timeS) {
    ++m_counts[f.messageId];
    auto& arrivals = m_arrivals[f.messageId];
    arrivals.push_back(timeS);
    while (!arrivals.empty() && arrivals.front() < timeS - kRateWindowS) arrivals.pop_front();
    if (auto m = mavlink::decodeObstacleDistance(f)) m_sectors = *m;
    else if (auto p = mavlink::decodeObstacleDistance3d(f)) {
        // One time_boot_ms is one scan (as ArduPilot reads it): a new time starts a new one.
        if (p->timeBootMs != m_scanTimeMs) m_scan.clear();
        m_scanTimeMs = p->timeBootMs;
        if (!mavlink::isEmptyScanMarker(*p)) m_scan.push_back(*p);
    } else if (mavlink::decodeHeartbeat(f)) {
        ++m_heartbeats;
        m_lastHeartbeatS = timeS;
    } else if (auto d = mavlink::decodeDistanceSensor(f)) m_range = *d;
    else if (auto v = mavlink::decodeVfrHud(f)) m_hud = *v;
    else if (auto l = mavlink::decodeLocalPositionNed(f)) m_position = *l;
}

std::vector<LinkMonitor::Rate> LinkMonitor::rates() const {
    std::vector<Rate> out;
    for (const auto& [id, count] : m_counts) {
        Rate r{messageName(id), count, 0};
        const auto& a = m_arrivals.at(id);
        if (a.size() >= 2 && a.back() > a.front()) r.perSecond = static_cast<double>(a.size() - 1) / (a.back() - a.front());
        out.push_back(r);
    }
    return out;
}

LinkMonitor replayTlog(const std::vector<mavlink::TlogRecord>& records, std::size_t count, double* lastTimeS) {
    LinkMonitor monitor;
    mavlink::Parser parser;
    double nowS = 0;
    for (std::size_t i = 0; i < std::min(count, records.size()); ++i) {
        nowS = static_cast<double>(records[i].unixTimeUs - records.front().unixTimeUs) / 1e6;
        parser.feed(records[i].frame.data(), records[i].frame.size());
        while (auto f = parser.next()) monitor.add(*f, nowS);
    }
    monitor.setParserCounts(parser.badCrc(), parser.unknown());
    if (lastTimeS) *lastTimeS = nowS;
    return monitor;
}

double LinkMonitor::heartbeatAgeS(double nowS) const { return m_lastHeartbeatS ? nowS - *m_lastHeartbeatS : NAN; }

std::string polarPlot(const mavlink::ObstacleDistance& m, int radiusRows) {
    const int rows = 2 * radiusRows + 1, cols = 4 * radiusRows + 1;
    std::vector<std::string> grid(static_cast<std::size_t>(rows), std::string(static_cast<std::size_t>(cols), ' '));
    const double increment = m.incrementF > 0 ? m.incrementF : m.increment;
    auto plot = [&](double bearingDeg, double r, char c) {
        const double a = bearingDeg * M_PI / 180.0;
        const int x = 2 * radiusRows + static_cast<int>(std::lround(2.0 * r * std::sin(a)));
        const int y = radiusRows - static_cast<int>(std::lround(r * std::cos(a)));
        if (x < 0 || y < 0 || x >= cols || y >= rows) return;
        char& cell = grid[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)];
        if (cell != 'o') cell = c;  // an obstacle is never drawn over
    };
    for (std::size_t i = 0; i < m.distancesCm.size(); ++i) {
        const std::uint16_t d = m.distancesCm[i];
        const double bearing = m.angleOffsetDeg + increment * static_cast<double>(i);
        if (d == 0xFFFF) continue;
        if (d > m.maxDistanceCm) plot(bearing, radiusRows, '.');
        else plot(bearing, std::max(1.0, radiusRows * static_cast<double>(d) / std::max<int>(1, m.maxDistanceCm)), 'o');
    }
    grid[static_cast<std::size_t>(radiusRows)][static_cast<std::size_t>(2 * radiusRows)] = '^';
    std::string out;
    for (const auto& row : grid) out += "  |" + row + "|\n";
    return out;
}

std::string LinkMonitor::report(double nowS, bool withPlot) const {
    std::ostringstream o;
    char line[256];
    for (const auto& r : rates()) {
        std::snprintf(line, sizeof line, "  %-22s %8llu  %6.1f /s\n", r.name.c_str(), static_cast<unsigned long long>(r.count), r.perSecond);
        o << line;
    }
    if (m_counts.empty()) o << "  nothing received yet\n";
    const double age = heartbeatAgeS(nowS);
    if (std::isnan(age)) o << "heartbeat: none\n";
    else {
        std::snprintf(line, sizeof line, "heartbeat: %s, last %.1f s ago\n", age <= 3.0 ? "alive" : "LOST", age);
        o << line;
    }
    std::snprintf(line, sizeof line, "errors: %llu bad CRC, %llu unknown message ids\n", static_cast<unsigned long long>(m_badCrc),
                  static_cast<unsigned long long>(m_unknown));
    o << line;
    if (m_sectors) {
        const auto& s = *m_sectors;
        int nearest = -1, known = 0, free = 0;
        for (std::size_t i = 0; i < s.distancesCm.size(); ++i) {
            const std::uint16_t d = s.distancesCm[i];
            if (d == 0xFFFF) continue;
            ++known;
            if (d > s.maxDistanceCm) ++free;
            else if (nearest < 0 || d < s.distancesCm[static_cast<std::size_t>(nearest)]) nearest = static_cast<int>(i);
        }
        std::snprintf(line, sizeof line, "sectors (time_usec %llu, max %.2f m, angle_offset %.1f deg, frame %u): %d known, %d free",
                      static_cast<unsigned long long>(s.timeUsec), s.maxDistanceCm / 100.0, s.angleOffsetDeg, s.frame, known, free);
        o << line;
        if (nearest >= 0) {
            std::snprintf(line, sizeof line, ", nearest %.2f m at %.0f deg", s.distancesCm[static_cast<std::size_t>(nearest)] / 100.0,
                          s.angleOffsetDeg + (s.incrementF > 0 ? s.incrementF : s.increment) * nearest);
            o << line;
        }
        o << "\n";
        if (withPlot) o << polarPlot(s);
    }
    if (m_counts.count(mavlink::kObstacleDistance3dId)) {
        o << "3D obstacles (latest scan, time_boot_ms " << m_scanTimeMs << "): " << m_scan.size() << "\n";
        for (const auto& p : m_scan) {
            std::snprintf(line, sizeof line, "  id %5u  FRD (%6.2f, %6.2f, %6.2f) m  %.2f m away\n", p.obstacleId, p.x, p.y, p.z,
                          std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z));
            o << line;
        }
    }
    if (m_range) {
        std::snprintf(line, sizeof line, "DISTANCE_SENSOR: %.2f m (type %u, orientation %u)\n", m_range->currentDistanceCm / 100.0, m_range->type,
                      m_range->orientation);
        o << line;
    }
    if (m_hud) {
        std::snprintf(line, sizeof line, "VFR_HUD: ground speed %.2f m/s\n", m_hud->groundspeed);
        o << line;
    }
    if (m_position) {
        std::snprintf(line, sizeof line, "LOCAL_POSITION_NED: speed %.2f m/s\n", std::hypot(m_position->vx, m_position->vy, m_position->vz));
        o << line;
    }
    return o.str();
}

}  // namespace parallax::flight
