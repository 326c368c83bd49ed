// parallax-cli fly: runs an exported bundle on a live (or recorded) source and tells the flight controller
// where the obstacles are over MAVLink; reads range sensors and speed back from it.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "pipeline/clip_recorder.hpp"
#include "deploy/bundle.hpp"
#include "mavlink/link.hpp"
#include "capture/paced_source.hpp"
#include "flight/mavlink_output.hpp"
#include <nlohmann/json.hpp>
#include "pipeline/engine.hpp"
#include "pipeline/sources.hpp"
#include "pipeline/result_io.hpp"
#include "stop_signal.hpp"

namespace parallax::cli {
namespace {

struct FlyOptions {
    std::string bundle, source, mavlinkUri, json, record, recordClip;
    std::int64_t frames = -1;
    bool loop = false;
    bool noPace = false;
};

/// The frame's JSON line (pipeline::obstaclesJson) with what the flight controller was sent under "link".
std::string flightJson(const pipeline::FrameResult& r, const flight::SentFrame& sent) {
    nlohmann::json line = nlohmann::json::parse(pipeline::obstaclesJson(r));
    nlohmann::json points = nlohmann::json::array();
    for (const auto& m : sent.obstacles3d) points.push_back({{"id", m.obstacleId}, {"frd_m", {m.x, m.y, m.z}}});
    line["link"] = {{"sectors_cm", sent.sectorsSent ? nlohmann::json(sent.sectorsCm) : nlohmann::json(nullptr)},
                    {"obstacles_3d", points},
                    {"latency_ms", std::isfinite(sent.latencyMs) ? nlohmann::json(sent.latencyMs) : nlohmann::json(nullptr)}};
    return line.dump();
}

/// The end of a flight: frames, latency percentiles and what to set in the flight controller.
nlohmann::json flightSummary(std::int64_t frames, const flight::LatencyStats& latency) {
    auto ms = [](double v) { return std::isfinite(v) ? nlohmann::json(std::round(v * 100) / 100) : nlohmann::json(nullptr); };
    return {{"summary",
             {{"frames", frames},
              {"latency_ms", {{"median", ms(latency.median())}, {"p95", ms(latency.percentile(95))}, {"p99", ms(latency.percentile(99))}}}}}};
}


using Clock = std::chrono::steady_clock;

/// The newest speed and range readings from the flight controller, with their arrival times. Speeds are
/// passed on as received: the pipeline judges them (threshold.max_speed_mps), counts and reports what it
/// refuses, and falls back to the manual speed, the one rule for clips and flights alike.
class LiveSensors {
public:
    explicit LiveSensors(double timeoutS) : m_timeoutS(timeoutS) {}
    void speed(double mps) {
        std::lock_guard lock(m_mutex);
        m_speed = mps;
        m_speedAt = Clock::now();
    }
    void range(const std::string& id, double m, double minM, double maxM) {
        std::lock_guard lock(m_mutex);
        if (!std::isfinite(m) || m <= 0 || m < minM || m > maxM) {  // 0 and out-of-range readings never cull
            ++m_rejected;
            return;
        }
        m_ranges[id] = {m, Clock::now()};
    }
    pipeline::SensorInputs now() const {
        std::lock_guard lock(m_mutex);
        pipeline::SensorInputs in;
        const auto t = Clock::now();
        if (m_speedAt && std::chrono::duration<double>(t - *m_speedAt).count() <= m_timeoutS) {
            in.hasSpeed = true;
            in.speedMps = m_speed;
        }
        for (const auto& [id, r] : m_ranges) in.ranges.push_back({id, r.first, std::chrono::duration<double>(t - r.second).count()});
        return in;
    }
    std::uint64_t rejected() const {
        std::lock_guard lock(m_mutex);
        return m_rejected;
    }

private:
    mutable std::mutex m_mutex;
    double m_timeoutS;
    double m_speed = 0;
    std::optional<Clock::time_point> m_speedAt;
    std::map<std::string, std::pair<double, Clock::time_point>> m_ranges;
    std::uint64_t m_rejected = 0;
};

/// DISTANCE_SENSOR type -> the culling filter's sensor ids (cull.ultrasonic.*, cull.tof.*).
std::string rangeSensorId(std::uint8_t type) { return type == 1 ? "ultrasonic" : "tof"; }  // 1 = MAV_DISTANCE_SENSOR_ULTRASOUND

int flyCommand(const FlyOptions& o) {
    // The link URIs are arguments: a malformed one is a usage error (exit 2) before anything is opened.
    if (!o.mavlinkUri.empty())
        if (auto a = mavlink::parseLinkUri(o.mavlinkUri); !a) return failUsage("--mavlink: " + a.error());
    if (!o.json.empty() && o.json != "-")
        if (auto a = mavlink::parseLinkUri(o.json); !a) return failUsage("--json: " + a.error() + " (or - for stdout)");
    auto bundle = deploy::readBundle(o.bundle);
    if (!bundle) return fail("bundle refused: " + bundle.error());
    const config::PipelineConfig& cfg = bundle->config;

    // The bundle's config and calibration are fixed for the whole flight: configured once, kept across reopens.
    pipeline::Pipeline pipe;
    if (Status s = pipe.configure(cfg, bundle->calibration); !s) return fail(s.message());

    // The source is opened before anything is written or started: a flight that cannot start leaves no
    // recording, no half-written .tlog and no thread behind (later failures reopen with back-off).
    installStopHandlers();
    auto firstOpen = pipeline::openAnySource(o.source);
    if (!firstOpen) {
        if (!stopRequested()) return fail(firstOpen.error());
        std::fprintf(stderr, "fly: 0 frames, stopped by signal while opening the source\n");
        return kExitOk;
    }
    // The bundle is for one camera: a source of another image size is refused, at the first open and every reopen.
    auto sizeMismatch = [&](const capture::StereoSource& source) -> std::string {
        const cv::Size size = source.info().size, expected = bundle->calibration.imageSize;
        if (size.empty() || size == expected) return {};
        return "bundle refused: its calibration is for " + std::to_string(expected.width) + "x" + std::to_string(expected.height) +
               ", the source delivers " + std::to_string(size.width) + "x" + std::to_string(size.height);
    };
    if (const std::string why = sizeMismatch(*firstOpen->source); !why.empty()) return fail(why);
    bool firstUsed = false;

    flight::MavlinkOutput out(cfg, flight::MavlinkOutput::TimeBase::CaptureClock);
    if (!o.mavlinkUri.empty())
        if (Status s = out.openLink(o.mavlinkUri); !s) return fail(s.message());
    if (!o.record.empty())
        if (Status s = out.openRecording(o.record); !s) return fail(s.message());
    std::unique_ptr<mavlink::Link> jsonLink;
    if (!o.json.empty() && o.json != "-") {
        auto l = mavlink::openLink(o.json);  // a udp: target; JSON lines go out as datagrams
        if (!l) return fail("--json: " + l.error());
        jsonLink = std::move(*l);
    }

    LiveSensors sensors(cfg.mavlink.sensorTimeoutS);
    std::atomic<bool> threadsStop{false};
    // Heartbeat at 1 Hz and the receiver, independent of the frame rate (and of capture stalls).
    std::thread heartbeat([&] {
        while (!threadsStop) {
            if (Status s = out.heartbeat(); !s) std::cerr << "warning: " << s.message() << "\n";
            for (int i = 0; i < 10 && !threadsStop; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
    });
    std::thread receiver([&] {
        if (!out.link()) return;
        mavlink::Parser parser;
        while (!threadsStop) {
            auto bytes = out.link()->receive(100);
            if (!bytes || bytes->empty()) continue;
            parser.feed(bytes->data(), bytes->size());
            while (auto f = parser.next()) {
                if (auto d = mavlink::decodeDistanceSensor(*f))
                    sensors.range(rangeSensorId(d->type), d->currentDistanceCm / 100.0, d->minDistanceCm / 100.0, d->maxDistanceCm / 100.0);
                else if (auto v = mavlink::decodeVfrHud(*f))
                    sensors.speed(v->groundspeed);
                else if (auto p = mavlink::decodeLocalPositionNed(*f))
                    sensors.speed(std::hypot(p->vx, p->vy, p->vz));
            }
        }
    });
    auto stopThreads = [&] {
        threadsStop = true;
        heartbeat.join();
        receiver.join();
    };

    std::unique_ptr<pipeline::ClipRecorder> recorder;
    if (!o.recordClip.empty()) {
        auto r = pipeline::ClipRecorder::start(o.recordClip, {o.source, cfg, bundle->calibration});
        if (!r) {
            stopThreads();
            return fail("--record: " + r.error());
        }
        recorder = std::move(*r);
    }

    std::int64_t done = 0;
    int reopenDelayMs = 250;
    bool first = true;
    while (!stopRequested()) {
        auto opened = !firstUsed ? std::move(firstOpen) : pipeline::openAnySource(o.source);
        firstUsed = true;
        if (!opened) {
            if (stopRequested()) break;  // the signal ended the open: a normal stop
            if (first) {
                stopThreads();
                return fail(opened.error());
            }
            std::fprintf(stderr, "capture: %s; reopening in %.2f s\n", opened.error().c_str(), reopenDelayMs / 1000.0);
        } else {
            if (const std::string why = sizeMismatch(*opened->source); !why.empty()) {
                stopThreads();
                return fail(why);
            }
            const capture::SensorTracks none;
            pipeline::Engine::Options options{o.frames < 0 ? -1 : o.frames - done, true, [&](double) { return sensors.now(); }, recorder.get()};
            // A recording flies on the bench at its frame times (a flight controller sees a camera's rate); --no-pace
            // runs it flat out. Live sources pace themselves.
            capture::PacedSource paced(*opened->source);
            capture::StereoSource& input = o.noPace ? *opened->source : paced;
            out.restart();  // a reopened or looped source: the sector filter's window starts again
            pipeline::Engine engine(pipe, input, none, [&](pipeline::FrameResult&& r) {
                auto sent = out.publish(r);
                if (!sent) std::cerr << "warning: " << sent.error() << "\n";
                if (!o.json.empty() && sent) {
                    const std::string line = flightJson(r, *sent);
                    if (jsonLink) (void)jsonLink->send(std::vector<std::uint8_t>(line.begin(), line.end()));
                    else std::printf("%s\n", line.c_str());
                    std::fflush(stdout);
                }
                ++done;
            }, options);
            setRunningEngine(&engine);
            const Status status = engine.run();
            setRunningEngine(nullptr);
            if (status) {
                reopenDelayMs = 250;
                if (stopRequested() || (o.frames >= 0 && done >= o.frames)) break;
                if (!o.loop && !opened->source->info().live) break;  // a recording ended
                continue;  // a live source ended (or --loop): open it again
            }
            std::fprintf(stderr, "capture: %s; reopening in %.2f s\n", status.message().c_str(), reopenDelayMs / 1000.0);
        }
        first = false;
        for (int waited = 0; waited < reopenDelayMs && !stopRequested(); waited += 50) std::this_thread::sleep_for(std::chrono::milliseconds(50));
        reopenDelayMs = std::min(5000, reopenDelayMs * 2);  // back-off up to 5 s
    }
    stopThreads();
    if (recorder) {
        const Status s = recorder->finish();
        std::fprintf(stderr, "fly: recorded %lld frames into %s%s\n", static_cast<long long>(recorder->framesWritten()), o.recordClip.c_str(),
                     s ? "" : (" (" + s.message() + ")").c_str());
    }
    std::fprintf(stderr, "fly: %lld frames, %llu range readings rejected%s\n", static_cast<long long>(done),
                 static_cast<unsigned long long>(sensors.rejected()), stopRequested() ? ", stopped by signal" : "");
    const flight::LatencyStats& latency = out.latency();
    if (latency.count() > 0) {
        std::fprintf(stderr, "fly: latency capture -> MAVLink sent: median %.1f ms, p95 %.1f ms, p99 %.1f ms over %zu frames\n", latency.median(),
                     latency.percentile(95), latency.percentile(99), latency.count());
        std::fprintf(stderr, "fly: set PX4 CP_DELAY to about %.2f s (p95); ArduPilot takes the delay from the messages' time fields "
                             "and PRX1_* filters, see docs/drone.md\n", latency.percentile(95) / 1000.0);
    }
    if (!o.json.empty()) {
        const std::string line = flightSummary(done, latency).dump();
        if (jsonLink) (void)jsonLink->send(std::vector<std::uint8_t>(line.begin(), line.end()));
        else std::printf("%s\n", line.c_str());
        std::fflush(stdout);
    }
    for (const auto& [reason, count] : pipe.rejectionCounts())
        std::fprintf(stderr, "fly: rejected sensor inputs: %llu x %s\n", static_cast<unsigned long long>(count), reason.c_str());
    return kExitOk;
}

}  // namespace

Handler addFlyCommand(CLI::App& app) {
    auto o = std::make_shared<FlyOptions>();
    CLI::App* cmd = app.add_subcommand("fly", "Run a bundle on a camera and send OBSTACLE_DISTANCE (and OBSTACLE_DISTANCE_3D) + HEARTBEAT over MAVLink");
    cmd->add_option("--bundle", o->bundle, "Bundle folder written by `parallax-cli export` or the GUI")->required();
    cmd->add_option("--source", o->source, "Source URI, e.g. v4l2:/dev/video0 (a clip or sample: flies on the bench)")->required();
    cmd->add_option("--mavlink", o->mavlinkUri, "udp:HOST:PORT or serial:/dev/ttyX:BAUD");
    cmd->add_option("--json", o->json, "Also write each frame's obstacles as a JSON line: - for stdout, or udp:HOST:PORT");
    cmd->add_option("--record-mavlink", o->record, "Write the exact MAVLink bytes sent to FILE (.tlog layout)");
    cmd->add_option("--record", o->recordClip, "Record the raw camera stream (lossless, with frame times and the MAVLink speed and "
                                               "range inputs) into the new clip folder DIR; review it with --source sample:DIR");
    cmd->add_option("--frames", o->frames, "Stop after this many frames")->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 40));
    cmd->add_flag("--loop", o->loop, "Start a recording again when it ends (bench tests, soak)");
    cmd->add_flag("--no-pace", o->noPace, "Fly a recording as fast as it is processed instead of at its frame times");
    return [o] { return flyCommand(*o); };
}

}  // namespace parallax::cli
