#include "capture/sensor_tracks.hpp"

#include "base/text_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "base/strings.hpp"

namespace parallax::capture {
namespace {

std::optional<TimedValue> latestAt(const std::vector<TimedValue>& v, double t) {
    auto it = std::upper_bound(v.begin(), v.end(), t, [](double tt, const TimedValue& s) { return tt < s.timeS; });
    if (it == v.begin()) return std::nullopt;
    return *(it - 1);
}

Result<double> number(const std::string& text, const std::string& where) {
    try {
        std::size_t used = 0;
        const double v = std::stod(text, &used);
        if (used != text.size()) throw std::invalid_argument(text);
        return v;
    } catch (const std::exception&) {
        return Status::error(where + ": '" + text + "' is not a number");
    }
}

/// Reads a CSV with the given header; calls row(fields, "file:line") for each data row.
template <class F>
Status readCsv(const std::string& path, const std::string& header, F&& row) {
    if (Status s = checkReadableFile(path, "CSV track"); !s) return s;
    std::ifstream in(path);
    if (!in) return Status::error(path + ": cannot open");
    std::string line;
    int n = 0;
    if (!std::getline(in, line) || text::trim(line) != header)
        return Status::error(path + ":1: expected the header '" + header + "'");
    ++n;
    while (std::getline(in, line)) {
        ++n;
        if (text::trim(line).empty()) continue;
        auto fields = text::split(text::trim(line), ',');
        for (auto& f : fields) f = text::trim(f);
        if (Status s = row(fields, path + ":" + std::to_string(n)); !s) return s;
    }
    return Status::ok();
}

}  // namespace

Result<SensorTracks> SensorTracks::load(const std::string& telemetry, const std::string& range) {
    SensorTracks t;
    if (!telemetry.empty()) {
        Status s = readCsv(telemetry, "time_s,speed_mps", [&](const std::vector<std::string>& f, const std::string& where) -> Status {
            if (f.size() != 2) return Status::error(where + ": expected time_s,speed_mps");
            auto time = number(f[0], where);
            auto speed = number(f[1], where);
            if (!time) return time.status();
            if (!speed) return speed.status();
            if (!t.m_speed.empty() && *time < t.m_speed.back().timeS) return Status::error(where + ": time goes backwards");
            t.m_speed.push_back({*time, *speed});
            return Status::ok();
        });
        if (!s) return s;
    }
    if (!range.empty()) {
        Status s = readCsv(range, "time_s,sensor_id,distance_m", [&](const std::vector<std::string>& f, const std::string& where) -> Status {
            if (f.size() != 3) return Status::error(where + ": expected time_s,sensor_id,distance_m");
            auto time = number(f[0], where);
            auto dist = number(f[2], where);
            if (!time) return time.status();
            if (!dist) return dist.status();
            auto it = std::find_if(t.m_range.begin(), t.m_range.end(), [&](const auto& p) { return p.first == f[1]; });
            if (it == t.m_range.end()) {
                t.m_range.emplace_back(f[1], std::vector<TimedValue>{});
                it = t.m_range.end() - 1;
            }
            if (!it->second.empty() && *time < it->second.back().timeS) return Status::error(where + ": time goes backwards");
            it->second.push_back({*time, *dist});
            return Status::ok();
        });
        if (!s) return s;
    }
    return t;
}

Result<SensorTracks> SensorTracks::fromClip(const std::string& dir) {
    namespace fs = std::filesystem;
    const auto tel = fs::path(dir) / "telemetry.csv", rng = fs::path(dir) / "range.csv";
    return load(fs::exists(tel) ? tel.string() : std::string(), fs::exists(rng) ? rng.string() : std::string());
}

std::optional<TimedValue> SensorTracks::speedAt(double t) const { return latestAt(m_speed, t); }

std::vector<std::pair<std::string, TimedValue>> SensorTracks::rangeAt(double t) const {
    std::vector<std::pair<std::string, TimedValue>> out;
    for (const auto& [id, samples] : m_range)
        if (auto s = latestAt(samples, t)) out.emplace_back(id, *s);
    return out;
}

}  // namespace parallax::capture
