#include "flight/flight.hpp"

#include <cmath>
#include <cstdio>
#include <thread>

#include "capture/paced_source.hpp"
#include "capture/source_uri.hpp"
#include "flight/flight_messages.hpp"
#include "mavlink/link.hpp"
#include "pipeline/clip_recorder.hpp"
#include "pipeline/engine.hpp"
#include "pipeline/sources.hpp"

namespace parallax::flight {
namespace {

std::string seconds(double s) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f s", s);
    return text;
}

}  // namespace

void LiveSensors::speed(double mps) {
    std::lock_guard lock(m_mutex);
    m_speed = mps;
    m_speedAt = Clock::now();
}

void LiveSensors::range(const std::string& id, double m, double minM, double maxM) {
    std::lock_guard lock(m_mutex);
    if (!std::isfinite(m) || m <= 0 || m < minM || m > maxM) {  // 0 and out-of-range readings never cull
        ++m_rejected;
        return;
    }
    m_ranges[id] = {m, Clock::now()};
}

pipeline::SensorInputs LiveSensors::now() const {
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

std::uint64_t LiveSensors::rejected() const {
    std::lock_guard lock(m_mutex);
    return m_rejected;
}

std::string rangeSensorId(std::uint8_t type) { return name(type == 1 ? filter::RangeSensor::Ultrasonic : filter::RangeSensor::Tof); }

/// One stereo head: its bundle (config fixed for the whole flight), pipeline, source and live inputs.
struct Flight::Head {
    std::size_t index = 0;
    std::string bundlePath, sourceUri;
    deploy::Bundle bundle;
    pipeline::Pipeline pipe;
    std::optional<pipeline::OpenedSource> firstOpen;  ///< opened by prepare(), flown first
    std::unique_ptr<LiveSensors> sensors;
    std::atomic<std::int64_t> done{0};
    std::string fatal;                    ///< an error that ends the whole flight (set once, read after the threads joined)
    pipeline::Engine* running = nullptr;  ///< guarded by m_runningMutex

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

Flight::~Flight() = default;

Result<std::unique_ptr<Flight>> Flight::prepare(const FlightSettings& settings, Log log) {
    if (settings.heads.empty()) return Status::error("fly: no camera to fly");
    if (settings.heads.size() > FlightSettings::kMaxHeads)
        return Status::error("fly: at most " + std::to_string(FlightSettings::kMaxHeads) + " cameras");
    if (settings.heads.size() > 1 && !settings.recordClip.empty())
        return Status::error("fly: --record keeps one camera's stream; fly one camera to record it");
    std::unique_ptr<Flight> f(new Flight());
    f->m_settings = settings;
    f->m_log = log ? std::move(log) : [](const std::string&) {};
    for (std::size_t i = 0; i < settings.heads.size(); ++i) {
        auto head = std::make_unique<Head>();
        head->index = i;
        head->bundlePath = settings.heads[i].bundlePath;
        head->sourceUri = settings.heads[i].sourceUri;
        // The bundle's calibration is what flies; a mask on the source would be read, checked and then not used.
        if (auto uri = capture::parseSourceUri(head->sourceUri); uri && !uri->option("self_mask").empty())
            return Status::error(head->sourceUri + ": ?self_mask= is not used by fly; the bundle's calibration.yaml holds the self mask "
                                 "(parallax-cli export --self-mask FILE)");
        auto bundle = deploy::readBundle(head->bundlePath);
        if (!bundle) return Status::error("bundle refused: " + bundle.error());
        head->bundle = std::move(*bundle);
        if (Status s = head->pipe.configure(head->bundle.config, head->bundle.calibration); !s) return Status::error(head->bundlePath + ": " + s.message());
        auto opened = pipeline::openSourceWith(head->sourceUri, head->bundle.calibration);
        if (!opened) return opened.status();
        if (const std::string why = head->sizeMismatch(*opened->source); !why.empty()) return Status::error(why);
        // The bundle's calibration is what flies. The source's own (a ?calibration=, a clip's calibration.yaml) may
        // describe the same cameras; other cameras are refused, not silently replaced.
        if (const std::string path = opened->source->info().calibrationPath; !path.empty()) {
            auto c = calib::loadCalibration(path, head->bundle.calibration.imageSize);
            if (!c) return Status::error(head->sourceUri + ": " + c.error());
            if (!calib::sameCameras(*c, head->bundle.calibration))
                return Status::error(head->sourceUri + ": its calibration " + path + " is not the bundle's calibration.yaml, which is what "
                                     "flies; export a bundle with it (parallax-cli export --calibration " + path + ") or leave it off");
        }
        head->firstOpen = std::move(*opened);
        head->sensors = std::make_unique<LiveSensors>(head->bundle.config.mavlink.sensorTimeoutS);
        f->m_heads.push_back(std::move(head));
    }
    std::vector<config::PipelineConfig> configs;
    for (const auto& h : f->m_heads) configs.push_back(h->bundle.config);
    f->m_out = std::make_unique<MavlinkOutput>(configs, MavlinkOutput::TimeBase::CaptureClock);
    if (!settings.mavlinkUri.empty())
        if (Status s = f->m_out->openLink(settings.mavlinkUri); !s) return s;
    // The clip recording refuses a folder that holds anything; the .tlog (which replaces a file of that name) comes
    // last, so a flight refused for any other reason truncates nobody's recording.
    if (!settings.recordClip.empty()) {
        const Head& h = *f->m_heads[0];
        auto r = pipeline::ClipRecorder::start(settings.recordClip, {h.sourceUri, h.bundle.config, h.bundle.calibration});
        if (!r) return Status::error("--record: " + r.error());
        f->m_recorder = std::move(*r);
    }
    if (!settings.recordMavlink.empty())
        if (Status s = f->m_out->openRecording(settings.recordMavlink); !s) return s;
    return f;
}

std::string Flight::headName(std::size_t i) const { return m_heads.at(i)->name(); }

void Flight::stop() {
    m_stop = true;
    std::lock_guard lock(m_runningMutex);
    for (auto& h : m_heads)
        if (h->running) h->running->stop();
}

void Flight::fatal(Head& head, const std::string& why) {
    head.fatal = why;
    stop();
    if (m_settings.onFatal) m_settings.onFatal();
}

Status Flight::fly(const FrameSent& onFrame) {
    if (m_flown.exchange(true)) return Status::error("fly: this flight has flown; prepare another");
    {
        // Heartbeat at 1 Hz and the receiver, independent of the frame rate (and of capture stalls). Declared in this
        // block, so they are stopped and joined on every way out of it.
        std::jthread heartbeat([this](std::stop_token stop) {
            while (!stop.stop_requested()) {
                if (Status s = m_out->heartbeat(); !s) m_log("warning: " + s.message());
                for (int i = 0; i < 10 && !stop.stop_requested(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
            }
        });
        std::jthread receiver([this](std::stop_token stop) {
            mavlink::Parser parser;
            while (!stop.stop_requested() && m_out->link()) {
                auto bytes = m_out->link()->receive(100);
                if (!bytes || bytes->empty()) continue;
                parser.feed(bytes->data(), bytes->size());
                while (auto f = parser.next()) {
                    if (auto d = mavlink::decodeDistanceSensor(*f)) {
                        for (auto& h : m_heads)
                            if (rangeSensorFacesCamera(d->orientation, h->bundle.config.regions.mountYawDeg))
                                h->sensors->range(rangeSensorId(d->type), d->currentDistanceCm / 100.0, d->minDistanceCm / 100.0,
                                                  d->maxDistanceCm / 100.0);
                    } else if (auto v = mavlink::decodeVfrHud(*f)) {
                        for (auto& h : m_heads) h->sensors->speed(v->groundspeed);
                    } else if (auto p = mavlink::decodeLocalPositionNed(*f)) {
                        for (auto& h : m_heads) h->sensors->speed(std::hypot(p->vx, p->vy, p->vz));
                    }
                }
            }
        });
        {
            std::vector<std::jthread> others;  // head 0 flies on this thread, the others beside it
            for (std::size_t i = 1; i < m_heads.size(); ++i) others.emplace_back([this, &onFrame, i] { flyHead(*m_heads[i], onFrame); });
            flyHead(*m_heads[0], onFrame);
        }
    }  // the heartbeat and the receiver are asked to stop and joined here
    if (m_recorder) m_recordStatus = m_recorder->finish();
    for (const auto& h : m_heads)
        if (!h->fatal.empty()) return Status::error(h->fatal);
    return Status::ok();
}

void Flight::flyHead(Head& head, const FrameSent& onFrame) {
    // What throws here (a callback, an allocation) ends the flight like any fatal error: never std::terminate on a
    // head's thread, and never a head left flying while fly() waits for it.
    try {
        flyHeadUntilDone(head, onFrame);
    } catch (const std::exception& e) {
        fatal(head, head.name() + ": unexpected exception: " + e.what());
    } catch (...) {
        fatal(head, head.name() + ": unexpected exception");
    }
}

void Flight::flyHeadUntilDone(Head& head, const FrameSent& onFrame) {
    int reopenDelayMs = 250;
    bool firstUsed = false;
    const std::string prefix = m_heads.size() > 1 ? head.name() + ": " : "";
    while (!stopped()) {
        auto opened = !firstUsed ? Result<pipeline::OpenedSource>(std::move(*head.firstOpen)) : pipeline::openSourceWith(head.sourceUri, head.bundle.calibration);
        firstUsed = true;
        if (!opened) {
            if (stopped()) break;  // a stop ended the open: a normal stop
            m_log("capture: " + prefix + opened.error() + "; reopening in " + seconds(reopenDelayMs / 1000.0));
        } else {
            if (const std::string why = head.sizeMismatch(*opened->source); !why.empty()) {
                fatal(head, why);
                break;
            }
            // A recorded clip's speed and range tracks stand in for the live inputs the link has not given.
            capture::SensorTracks recorded;
            if (!opened->clipDir.empty()) {
                auto tracks = capture::SensorTracks::fromClip(opened->clipDir);
                if (!tracks) {
                    fatal(head, tracks.error());
                    break;
                }
                recorded = std::move(*tracks);
            }
            const std::int64_t frames = m_settings.frames, done = head.done;
            pipeline::Engine::Options options{frames < 0 ? -1 : frames - done, true,
                                              [&](double t) { return pipeline::liveOrRecorded(head.sensors->now(), recorded, t); },
                                              head.index == 0 ? m_recorder.get() : nullptr};
            // A recording flies on the bench at its frame times; unpaced it runs flat out. Live sources pace themselves.
            capture::PacedSource paced(*opened->source);
            capture::StereoSource& input = m_settings.pace ? static_cast<capture::StereoSource&>(paced) : *opened->source;
            m_out->restart(head.index);  // a reopened or looped source: the sector filter's window starts again
            pipeline::Engine engine(head.pipe, input, recorded, [&](pipeline::FrameResult&& r) {
                auto sent = m_out->publish(r, head.index);
                if (!sent) m_log("warning: " + sent.error());
                else if (onFrame) onFrame(r, head.index, *sent);
                ++head.done;
            }, options);
            {
                std::lock_guard lock(m_runningMutex);
                head.running = &engine;
            }
            if (stopped()) engine.stop();  // a stop() that came before the engine was registered
            const Status status = engine.run();
            {
                std::lock_guard lock(m_runningMutex);
                head.running = nullptr;
            }
            if (status) {
                reopenDelayMs = 250;
                if (stopped() || (frames >= 0 && head.done >= frames)) break;
                if (!m_settings.loop && !opened->source->info().live) break;  // a recording ended
                continue;  // a live source ended (or --loop): open it again
            }
            m_log("capture: " + prefix + status.message() + "; reopening in " + seconds(reopenDelayMs / 1000.0));
        }
        for (int waited = 0; waited < reopenDelayMs && !stopped(); waited += cancel::kPollMs)
            std::this_thread::sleep_for(std::chrono::milliseconds(cancel::kPollMs));
        reopenDelayMs = std::min(5000, reopenDelayMs * 2);  // back-off up to 5 s
    }
}

FlightReport Flight::report() const {
    FlightReport r;
    for (const auto& h : m_heads) {
        r.framesPerHead.push_back(h->done);
        r.rangeReadingsRejected += h->sensors->rejected();
        for (const auto& [reason, count] : h->pipe.rejectionCounts()) r.inputRejections[reason] += count;
    }
    r.latency = m_out->latency();
    if (m_recorder) {
        r.recording = m_recordStatus;
        r.framesRecorded = m_recorder->framesWritten();
    }
    return r;
}

}  // namespace parallax::flight
