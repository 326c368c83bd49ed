// parallax-cli fly: runs exported bundles on live (or recorded) sources, one stereo head each, and tells the flight
// controller where the obstacles are over MAVLink; reads range sensors and speed back from it.
#include <cmath>
#include <cstdio>
#include <mutex>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flight/flight.hpp"
#include "mavlink/link.hpp"
#include "pipeline/result_io.hpp"
#include "stop_signal.hpp"

namespace parallax::cli {
namespace {

struct FlyOptions {
    std::vector<std::string> bundles, sources;
    std::string mavlinkUri, json, record, recordClip;
    std::int64_t frames = -1;
    bool loop = false;
    bool noPace = false;
};

/// The frame's JSON line (pipeline::obstaclesJson) with the head it came from and what the flight controller was
/// sent under "link" (with several heads: the fused sectors and every head's points).
std::string flightJson(const pipeline::FrameResult& r, std::size_t head, const flight::SentFrame& sent) {
    nlohmann::json line = nlohmann::json::parse(pipeline::obstaclesJson(r));
    nlohmann::json points = nlohmann::json::array();
    for (const auto& m : sent.obstacles3d) points.push_back({{"id", m.obstacleId}, {"frd_m", {m.x, m.y, m.z}}});
    line["head"] = head;
    line["link"] = {{"sectors_cm", sent.sectorsSent ? nlohmann::json(sent.sectorsCm) : nlohmann::json(nullptr)},
                    {"obstacles_3d", points},
                    {"latency_ms", std::isfinite(sent.latencyMs) ? nlohmann::json(sent.latencyMs) : nlohmann::json(nullptr)}};
    return line.dump();
}

/// --json's destination: a datagram to the udp: link, or a line on stdout.
void writeJsonLine(mavlink::Link* link, const std::string& line) {
    if (link) (void)link->send(std::vector<std::uint8_t>(line.begin(), line.end()));
    else std::printf("%s\n", line.c_str());
    std::fflush(stdout);
}

/// The end of a flight: frames, latency percentiles.
nlohmann::json flightSummary(std::int64_t frames, const flight::LatencyStats& latency) {
    auto ms = [](double v) { return std::isfinite(v) ? nlohmann::json(std::round(v * 100) / 100) : nlohmann::json(nullptr); };
    return {{"summary",
             {{"frames", frames},
              {"latency_ms", {{"median", ms(latency.median())}, {"p95", ms(latency.percentile(95))}, {"p99", ms(latency.percentile(99))}}}}}};
}

int flyCommand(const FlyOptions& o) {
    // The link URIs are arguments: a malformed one is a usage error (exit 2) before anything is opened.
    if (!o.mavlinkUri.empty())
        if (auto a = mavlink::parseLinkUri(o.mavlinkUri); !a) return failUsage("--mavlink: " + a.error());
    if (!o.json.empty() && o.json != "-")
        if (auto a = mavlink::parseLinkUri(o.json); !a) return failUsage("--json: " + a.error() + " (or - for stdout)");
    if (o.bundles.size() != o.sources.size())
        return failUsage("fly: " + std::to_string(o.bundles.size()) + " --bundle but " + std::to_string(o.sources.size()) +
                         " --source: give one bundle per camera, in the same order");
    if (o.bundles.size() > flight::FlightSettings::kMaxHeads)
        return failUsage("fly: at most " + std::to_string(flight::FlightSettings::kMaxHeads) + " cameras");
    if (o.bundles.size() > 1 && !o.recordClip.empty()) return failUsage("fly: --record keeps one camera's stream; fly one camera to record it");

    flight::FlightSettings settings;
    for (std::size_t i = 0; i < o.bundles.size(); ++i) settings.heads.push_back({o.bundles[i], o.sources[i]});
    settings.mavlinkUri = o.mavlinkUri;
    settings.recordMavlink = o.record;
    settings.recordClip = o.recordClip;
    settings.frames = o.frames;
    settings.loop = o.loop;
    settings.pace = !o.noPace;
    settings.onFatal = [] { cancel::request(); };  // the process ends with the error: every wait in it may end now
    // Before the flight is prepared: a --json target that cannot be opened leaves no recording behind.
    std::unique_ptr<mavlink::Link> jsonLink;
    if (!o.json.empty() && o.json != "-") {
        auto l = mavlink::openLink(o.json);  // a udp: target; JSON lines go out as datagrams
        if (!l) return fail("--json: " + l.error());
        jsonLink = std::move(*l);
    }
    installStopHandlers();  // a signal sets the process's cancellation, which the flight and its engines poll
    auto prepared = flight::Flight::prepare(settings, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
    if (!prepared) {
        if (!stopRequested()) return fail(prepared.error());
        std::fprintf(stderr, "fly: 0 frames, stopped by signal while opening the source\n");
        return kExitOk;
    }
    flight::Flight& flight = **prepared;
    std::mutex jsonMutex;
    const Status flown = flight.fly([&](const pipeline::FrameResult& r, std::size_t head, const flight::SentFrame& sent) {
        if (o.json.empty()) return;
        const std::string line = flightJson(r, head, sent);
        std::lock_guard lock(jsonMutex);  // heads publish from their own threads: whole lines, one at a time
        writeJsonLine(jsonLink.get(), line);
    });

    const flight::FlightReport report = flight.report();
    if (report.recording)
        std::fprintf(stderr, "fly: recorded %lld frames into %s%s\n", static_cast<long long>(report.framesRecorded), o.recordClip.c_str(),
                     *report.recording ? "" : (" (" + report.recording->message() + ")").c_str());
    std::int64_t done = 0;
    for (std::size_t i = 0; i < report.framesPerHead.size(); ++i) {
        done += report.framesPerHead[i];
        if (report.framesPerHead.size() > 1)
            std::fprintf(stderr, "fly: %s: %lld frames\n", flight.headName(i).c_str(), static_cast<long long>(report.framesPerHead[i]));
    }
    std::fprintf(stderr, "fly: %lld frames, %llu range readings rejected%s\n", static_cast<long long>(done),
                 static_cast<unsigned long long>(report.rangeReadingsRejected), flown && stopRequested() ? ", stopped by signal" : "");
    const flight::LatencyStats& latency = report.latency;
    if (latency.count() > 0) {
        std::fprintf(stderr, "fly: latency capture -> MAVLink sent: median %.1f ms, p95 %.1f ms, p99 %.1f ms over %zu frames\n", latency.median(),
                     latency.percentile(95), latency.percentile(99), latency.count());
        std::fprintf(stderr, "fly: set PX4 CP_DELAY to about %.2f s (p95); ArduPilot has no such delay, see docs/drone.md\n",
                     latency.percentile(95) / 1000.0);
    }
    if (!o.json.empty()) writeJsonLine(jsonLink.get(), flightSummary(done, latency).dump());
    for (const auto& [reason, count] : report.inputRejections)
        std::fprintf(stderr, "fly: rejected sensor inputs: %llu x %s\n", static_cast<unsigned long long>(count), describe(reason).c_str());
    if (!flown) return fail(flown.message());
    return kExitOk;
}

}  // namespace

Handler addFlyCommand(CLI::App& app) {
    auto o = std::make_shared<FlyOptions>();
    CLI::App* cmd = app.add_subcommand("fly", "Run bundles on cameras and send OBSTACLE_DISTANCE (and OBSTACLE_DISTANCE_3D) + HEARTBEAT over MAVLink");
    cmd->add_option("--bundle", o->bundles, "Bundle folder written by `parallax-cli export` or the GUI; repeat with --source for each "
                                            "camera (its sectors.mount_yaw_deg says where it looks)")->required();
    cmd->add_option("--source", o->sources, "Source URI, e.g. v4l2:/dev/video0 (a clip or sample: flies on the bench); one per --bundle, "
                                            "in the same order")->required();
    cmd->add_option("--mavlink", o->mavlinkUri, "udp:HOST:PORT or serial:/dev/ttyX:BAUD");
    cmd->add_option("--json", o->json, "Also write each frame's obstacles as a JSON line: - for stdout, or udp:HOST:PORT");
    cmd->add_option("--record-mavlink", o->record, "Write the exact MAVLink bytes sent to FILE (.tlog layout)");
    cmd->add_option("--record", o->recordClip, "Record the raw camera stream (lossless, with frame times and the MAVLink speed and "
                                               "range inputs) into the new clip folder DIR; review it with --source sample:DIR");
    cmd->add_option("--frames", o->frames, "Stop after this many frames (of each camera)")->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 40));
    cmd->add_flag("--loop", o->loop, "Start a recording again when it ends (bench tests, soak)");
    cmd->add_flag("--no-pace", o->noPace, "Fly a recording as fast as it is processed instead of at its frame times");
    return [o] { return flyCommand(*o); };
}

}  // namespace parallax::cli
