// parallax-cli fly: runs exported bundles on live (or recorded) sources, one stereo head each, and tells the flight
// controller where the obstacles are over MAVLink; reads range sensors and speed back from it.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "capture/paced_source.hpp"
#include "commands.hpp"
#include "deploy/bundle.hpp"
#include "flight/flight_messages.hpp"
#include "flight/mavlink_output.hpp"
#include "mavlink/link.hpp"
#include "pipeline/clip_recorder.hpp"
#include "pipeline/engine.hpp"
#include "pipeline/result_io.hpp"
#include "pipeline/sources.hpp"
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

using Clock = std::chrono::steady_clock;
constexpr std::size_t kMaxCameras = 8;  ///< each has its own pipeline, matcher threads and capture thread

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
std::string rangeSensorId(std::uint8_t type) { return name(type == 1 ? filter::RangeSensor::Ultrasonic : filter::RangeSensor::Tof); }  // 1 = MAV_DISTANCE_SENSOR_ULTRASOUND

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

/// One stereo head: its bundle (config fixed for the whole flight), pipeline, source and live inputs.
struct Head {
    std::size_t index = 0;
    std::string bundlePath, sourceUri;
    deploy::Bundle bundle;
    pipeline::Pipeline pipe;
    std::optional<pipeline::OpenedSource> firstOpen;
    std::unique_ptr<LiveSensors> sensors;
    std::atomic<std::int64_t> done{0};
    std::string fatal;  ///< an error that ends the whole flight (set once, read after the threads joined)

    std::string name() const { return "head " + std::to_string(index) + " (" + sourceUri + ")"; }
    /// The bundle is for one camera: a source of another image size is refused, at the first open and every reopen.
    std::string sizeMismatch(const capture::StereoSource& source) const {
        const cv::Size size = source.info().size, expected = bundle.calibration.imageSize;
        if (size.empty() || size == expected) return {};
        return "bundle refused: " + bundlePath + ": its calibration is for " + std::to_string(expected.width) + "x" +
               std::to_string(expected.height) + ", the source delivers " + std::to_string(size.width) + "x" + std::to_string(size.height) +
               " (" + sourceUri + ")";
    }
};

class Flight {
public:
    Flight(const FlyOptions& o, std::vector<std::unique_ptr<Head>>& heads, flight::MavlinkOutput& out, mavlink::Link* jsonLink,
           pipeline::ClipRecorder* recorder)
        : m_o(o), m_heads(heads), m_out(out), m_jsonLink(jsonLink), m_recorder(recorder) {}

    /// Opens and reopens one head's source (back-off 0.25 s doubling to 5 s) until it ends, --frames, a signal or a
    /// fatal error (which stops every head).
    void run(Head& head) {
        int reopenDelayMs = 250;
        bool firstUsed = false;
        const std::string prefix = m_heads.size() > 1 ? head.name() + ": " : "";
        while (!stopRequested()) {
            auto opened = !firstUsed ? Result<pipeline::OpenedSource>(std::move(*head.firstOpen)) : pipeline::openAnySource(head.sourceUri);
            firstUsed = true;
            if (!opened) {
                if (stopRequested()) break;  // the signal ended the open: a normal stop
                std::fprintf(stderr, "capture: %s%s; reopening in %.2f s\n", prefix.c_str(), opened.error().c_str(), reopenDelayMs / 1000.0);
            } else {
                if (const std::string why = head.sizeMismatch(*opened->source); !why.empty()) {
                    head.fatal = why;
                    requestStop();
                    break;
                }
                // A recorded clip's speed and range tracks stand in for the live inputs the link has not given.
                capture::SensorTracks recorded;
                if (!opened->clipDir.empty()) {
                    auto tracks = capture::SensorTracks::fromClip(opened->clipDir);
                    if (!tracks) {
                        head.fatal = tracks.error();
                        requestStop();
                        break;
                    }
                    recorded = std::move(*tracks);
                }
                const std::int64_t done = head.done;
                pipeline::Engine::Options options{m_o.frames < 0 ? -1 : m_o.frames - done, true,
                                                  [&](double t) { return pipeline::liveOrRecorded(head.sensors->now(), recorded, t); },
                                                  head.index == 0 ? m_recorder : nullptr};
                // A recording flies on the bench at its frame times (a flight controller sees a camera's rate);
                // --no-pace runs it flat out. Live sources pace themselves.
                capture::PacedSource paced(*opened->source);
                capture::StereoSource& input = m_o.noPace ? *opened->source : paced;
                m_out.restart(head.index);  // a reopened or looped source: the sector filter's window starts again
                pipeline::Engine engine(head.pipe, input, recorded, [&](pipeline::FrameResult&& r) { publish(head, r); }, options);
                const Status status = engine.run();  // a signal stops it through the process's cancellation
                if (status) {
                    reopenDelayMs = 250;
                    if (stopRequested() || (m_o.frames >= 0 && head.done >= m_o.frames)) break;
                    if (!m_o.loop && !opened->source->info().live) break;  // a recording ended
                    continue;  // a live source ended (or --loop): open it again
                }
                std::fprintf(stderr, "capture: %s%s; reopening in %.2f s\n", prefix.c_str(), status.message().c_str(), reopenDelayMs / 1000.0);
            }
            for (int waited = 0; waited < reopenDelayMs && !stopRequested(); waited += 50) std::this_thread::sleep_for(std::chrono::milliseconds(50));
            reopenDelayMs = std::min(5000, reopenDelayMs * 2);  // back-off up to 5 s
        }
    }

private:
    void publish(Head& head, const pipeline::FrameResult& r) {
        auto sent = m_out.publish(r, head.index);
        if (!sent) std::cerr << "warning: " << sent.error() << "\n";
        if (!m_o.json.empty() && sent) {
            const std::string line = flightJson(r, head.index, *sent);
            std::lock_guard lock(m_jsonMutex);  // heads publish from their own threads: whole lines, one at a time
            writeJsonLine(m_jsonLink, line);
        }
        ++head.done;
    }

    const FlyOptions& m_o;
    std::vector<std::unique_ptr<Head>>& m_heads;
    flight::MavlinkOutput& m_out;
    mavlink::Link* m_jsonLink;
    pipeline::ClipRecorder* m_recorder;
    std::mutex m_jsonMutex;
};

int flyCommand(const FlyOptions& o) {
    // The link URIs are arguments: a malformed one is a usage error (exit 2) before anything is opened.
    if (!o.mavlinkUri.empty())
        if (auto a = mavlink::parseLinkUri(o.mavlinkUri); !a) return failUsage("--mavlink: " + a.error());
    if (!o.json.empty() && o.json != "-")
        if (auto a = mavlink::parseLinkUri(o.json); !a) return failUsage("--json: " + a.error() + " (or - for stdout)");
    if (o.bundles.size() != o.sources.size())
        return failUsage("fly: " + std::to_string(o.bundles.size()) + " --bundle but " + std::to_string(o.sources.size()) +
                         " --source: give one bundle per camera, in the same order");
    if (o.bundles.size() > kMaxCameras) return failUsage("fly: at most " + std::to_string(kMaxCameras) + " cameras");
    if (o.bundles.size() > 1 && !o.recordClip.empty()) return failUsage("fly: --record keeps one camera's stream; fly one camera to record it");

    // Every bundle is read and configured, and every source opened, before anything is written or started: a flight
    // that cannot start leaves no recording, no half-written .tlog and no thread behind (later failures reopen).
    std::vector<std::unique_ptr<Head>> heads;
    installStopHandlers();
    for (std::size_t i = 0; i < o.bundles.size(); ++i) {
        auto head = std::make_unique<Head>();
        head->index = i;
        head->bundlePath = o.bundles[i];
        head->sourceUri = o.sources[i];
        auto bundle = deploy::readBundle(o.bundles[i]);
        if (!bundle) return fail("bundle refused: " + bundle.error());
        head->bundle = std::move(*bundle);
        if (Status s = head->pipe.configure(head->bundle.config, head->bundle.calibration); !s) return fail(o.bundles[i] + ": " + s.message());
        auto opened = pipeline::openAnySource(o.sources[i]);
        if (!opened) {
            if (!stopRequested()) return fail(opened.error());
            std::fprintf(stderr, "fly: 0 frames, stopped by signal while opening the source\n");
            return kExitOk;
        }
        if (const std::string why = head->sizeMismatch(*opened->source); !why.empty()) return fail(why);
        head->firstOpen = std::move(*opened);
        head->sensors = std::make_unique<LiveSensors>(head->bundle.config.mavlink.sensorTimeoutS);
        heads.push_back(std::move(head));
    }

    std::vector<config::PipelineConfig> configs;
    for (const auto& h : heads) configs.push_back(h->bundle.config);
    flight::MavlinkOutput out(configs, flight::MavlinkOutput::TimeBase::CaptureClock);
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
                if (auto d = mavlink::decodeDistanceSensor(*f)) {
                    for (auto& h : heads)
                        if (flight::rangeSensorFacesCamera(d->orientation, h->bundle.config.regions.mountYawDeg))
                            h->sensors->range(rangeSensorId(d->type), d->currentDistanceCm / 100.0, d->minDistanceCm / 100.0,
                                              d->maxDistanceCm / 100.0);
                } else if (auto v = mavlink::decodeVfrHud(*f)) {
                    for (auto& h : heads) h->sensors->speed(v->groundspeed);
                } else if (auto p = mavlink::decodeLocalPositionNed(*f)) {
                    for (auto& h : heads) h->sensors->speed(std::hypot(p->vx, p->vy, p->vz));
                }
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
        auto r = pipeline::ClipRecorder::start(o.recordClip, {o.sources[0], heads[0]->bundle.config, heads[0]->bundle.calibration});
        if (!r) {
            stopThreads();
            return fail("--record: " + r.error());
        }
        recorder = std::move(*r);
    }

    Flight flight(o, heads, out, jsonLink.get(), recorder.get());
    {
        std::vector<std::jthread> others;  // head 0 flies on this thread, the others beside it
        for (std::size_t i = 1; i < heads.size(); ++i) others.emplace_back([&flight, &heads, i] { flight.run(*heads[i]); });
        flight.run(*heads[0]);
    }
    stopThreads();
    const bool signalled = stopRequested() && std::none_of(heads.begin(), heads.end(), [](const auto& h) { return !h->fatal.empty(); });
    if (recorder) {
        const Status s = recorder->finish();
        std::fprintf(stderr, "fly: recorded %lld frames into %s%s\n", static_cast<long long>(recorder->framesWritten()), o.recordClip.c_str(),
                     s ? "" : (" (" + s.message() + ")").c_str());
    }
    std::int64_t done = 0;
    std::uint64_t rejected = 0;
    for (const auto& h : heads) {
        done += h->done;
        rejected += h->sensors->rejected();
        if (heads.size() > 1) std::fprintf(stderr, "fly: %s: %lld frames\n", h->name().c_str(), static_cast<long long>(h->done.load()));
    }
    std::fprintf(stderr, "fly: %lld frames, %llu range readings rejected%s\n", static_cast<long long>(done),
                 static_cast<unsigned long long>(rejected), signalled ? ", stopped by signal" : "");
    const flight::LatencyStats& latency = out.latency();
    if (latency.count() > 0) {
        std::fprintf(stderr, "fly: latency capture -> MAVLink sent: median %.1f ms, p95 %.1f ms, p99 %.1f ms over %zu frames\n", latency.median(),
                     latency.percentile(95), latency.percentile(99), latency.count());
        std::fprintf(stderr, "fly: set PX4 CP_DELAY to about %.2f s (p95); ArduPilot has no such delay, see docs/drone.md\n",
                     latency.percentile(95) / 1000.0);
    }
    if (!o.json.empty()) writeJsonLine(jsonLink.get(), flightSummary(done, latency).dump());
    for (const auto& h : heads)
        for (const auto& [reason, count] : h->pipe.rejectionCounts())
            std::fprintf(stderr, "fly: rejected sensor inputs: %llu x %s\n", static_cast<unsigned long long>(count), name(reason));
    for (const auto& h : heads)
        if (!h->fatal.empty()) return fail(h->fatal);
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
