// parallax-cli mavlink listen: decodes and prints what arrives on a MAVLink link or is in a .tlog, as a flight
// controller would receive it: message rates, heartbeat, the sectors as a polar plot, 3D obstacles, the inputs,
// CRC errors. The check at the other end of `fly`.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flight/link_monitor.hpp"
#include "mavlink/link.hpp"
#include "mavlink/tlog.hpp"
#include "stop_signal.hpp"

namespace parallax::cli {
namespace {

struct ListenOptions {
    std::string link, tlog;
    double durationS = 0;  ///< 0: until a signal
    double intervalS = 1.0;
    bool json = false;
};

nlohmann::json reportJson(const flight::LinkMonitor& m, double nowS) {
    nlohmann::json rates = nlohmann::json::object();
    for (const auto& r : m.rates()) rates[r.name] = {{"count", r.count}, {"per_s", r.perSecond}};
    nlohmann::json points = nlohmann::json::array();
    for (const auto& p : m.obstacles3d()) points.push_back({{"id", p.obstacleId}, {"frd_m", {p.x, p.y, p.z}}});
    const double age = m.heartbeatAgeS(nowS);
    nlohmann::json j = {{"time_s", nowS},
                        {"messages", rates},
                        {"heartbeat_age_s", std::isnan(age) ? nlohmann::json(nullptr) : nlohmann::json(age)},
                        {"bad_crc", m.badCrc()},
                        {"unknown", m.unknown()},
                        {"sectors_cm", m.sectors() ? nlohmann::json(m.sectors()->distancesCm) : nlohmann::json(nullptr)},
                        {"max_distance_cm", m.sectors() ? nlohmann::json(m.sectors()->maxDistanceCm) : nlohmann::json(nullptr)},
                        {"obstacles_3d", points}};
    if (m.distanceSensor()) j["distance_sensor_m"] = m.distanceSensor()->currentDistanceCm / 100.0;
    if (m.vfrHud()) j["groundspeed_mps"] = m.vfrHud()->groundspeed;
    return j;
}

void print(const ListenOptions& o, const std::string& what, const flight::LinkMonitor& m, double nowS) {
    if (o.json) std::printf("%s\n", reportJson(m, nowS).dump().c_str());
    else std::printf("== %s, %.1f s\n%s\n", what.c_str(), nowS, m.report(nowS).c_str());
    std::fflush(stdout);
}

int listenTlog(const ListenOptions& o) {
    auto records = mavlink::readTlog(o.tlog);
    if (!records) return fail(records.error());
    double lastS = 0;
    const flight::LinkMonitor monitor = flight::replayTlog(*records, records->size(), &lastS);
    print(o, o.tlog + " (" + std::to_string(records->size()) + " records)", monitor, lastS);
    return kExitOk;
}

int listenLink(const ListenOptions& o) {
    auto link = mavlink::openListener(o.link);
    if (!link) return fail(link.error());
    installStopHandlers();
    flight::LinkMonitor monitor;
    mavlink::Parser parser;
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    auto nowS = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
    double nextReportS = o.intervalS;
    std::fprintf(stderr, "listening on %s (Ctrl+C to stop)\n", o.link.c_str());
    while (!stopRequested() && (o.durationS <= 0 || nowS() < o.durationS)) {
        auto bytes = (*link)->receive(50);
        if (!bytes) return fail(bytes.error());
        if (!bytes->empty()) {
            parser.feed(bytes->data(), bytes->size());
            while (auto f = parser.next()) monitor.add(*f, nowS());
            monitor.setParserCounts(parser.badCrc(), parser.unknown());
        }
        if (nowS() >= nextReportS) {
            print(o, o.link, monitor, nowS());
            nextReportS += o.intervalS;
        }
    }
    print(o, o.link + " (end)", monitor, nowS());
    return kExitOk;
}

}  // namespace

Handler addMavlinkCommand(CLI::App& app) {
    auto o = std::make_shared<ListenOptions>();
    CLI::App* cmd = app.add_subcommand("mavlink", "MAVLink tools: what a flight controller receives");
    cmd->require_subcommand(1);
    CLI::App* listen = cmd->add_subcommand("listen", "Decode and print what arrives on a link (or is in a .tlog): rates, heartbeat, "
                                                     "sectors as a polar plot, 3D obstacles, inputs, CRC errors");
    listen->add_option("link", o->link, "udp:HOST:PORT to listen on (e.g. udp:0.0.0.0:14550), or serial:/dev/ttyX:BAUD");
    listen->add_option("--tlog", o->tlog, "Read a .tlog recording (fly --record-mavlink, QGroundControl, MAVProxy) instead of a link");
    listen->add_option("--duration", o->durationS, "Stop after this many seconds (default: until Ctrl+C)")->check(CLI::Range(0.0, 1e7));
    listen->add_option("--interval", o->intervalS, "Print a report every this many seconds")->check(CLI::Range(0.05, 3600.0));
    listen->add_flag("--json", o->json, "One JSON object per report instead of text");
    return [o] {
        if (o->link.empty() == o->tlog.empty()) return failUsage("mavlink listen: give a link URI or --tlog FILE (one of them)");
        if (!o->link.empty())
            if (auto a = mavlink::parseLinkUri(o->link); !a) return failUsage("mavlink listen: " + a.error());
        return o->tlog.empty() ? listenLink(*o) : listenTlog(*o);
    };
}

}  // namespace parallax::cli
