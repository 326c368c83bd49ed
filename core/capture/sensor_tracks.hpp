#pragma once
/// Timestamped sensor tracks beside a clip: telemetry.csv (time_s,speed_mps) and range.csv
/// (time_s,sensor_id,distance_m). Looked up by frame time: the latest sample at or before it.
#include <optional>
#include <string>
#include <vector>

#include "base/status.hpp"

namespace parallax::capture {

struct TimedValue {
    double timeS = 0;
    double value = 0;
};

class SensorTracks {
public:
    /// Empty paths are skipped; errors name the file and line.
    static Result<SensorTracks> load(const std::string& telemetryCsv, const std::string& rangeCsv);
    /// telemetry.csv / range.csv in a clip folder, each when present.
    static Result<SensorTracks> fromClip(const std::string& dir);

    bool hasTelemetry() const { return !m_speed.empty(); }
    bool hasRange() const { return !m_range.empty(); }
    /// Latest speed at or before t, with its age; nullopt before the first sample.
    std::optional<TimedValue> speedAt(double t) const;
    /// Latest reading of each sensor at or before t: (sensor id, sample).
    std::vector<std::pair<std::string, TimedValue>> rangeAt(double t) const;

private:
    std::vector<TimedValue> m_speed;
    std::vector<std::pair<std::string, std::vector<TimedValue>>> m_range;
};

}  // namespace parallax::capture
