#pragma once
/// The flight runtime: exported bundles flown on live (or recorded) sources, one stereo head each, telling the
/// flight controller where the obstacles are over MAVLink and reading its range sensors and speed back.
///   per head:      open source -> Engine (the one frame loop) -> MavlinkOutput::publish; on a failure or the end of a
///                  live source, reopen with back-off (0.25 s doubling to 5 s)
///   heartbeat:     1 Hz, independent of the frame rate and of capture stalls
///   receiver:      DISTANCE_SENSOR, VFR_HUD, LOCAL_POSITION_NED -> LiveSensors -> each head's sensor inputs
/// Every thread is a std::jthread owned by fly(): they are stopped and joined on every path out of it.
/// `parallax-cli fly` parses its arguments into FlightSettings and prints what the callbacks report.
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "base/cancel.hpp"
#include "deploy/bundle.hpp"
#include "flight/latency_stats.hpp"
#include "flight/mavlink_output.hpp"
#include "pipeline/pipeline.hpp"

namespace parallax::pipeline {
class ClipRecorder;
}  // namespace parallax::pipeline

namespace parallax::flight {

/// The newest speed and range readings from the flight controller, with their arrival times. Speeds are passed on
/// as received: the pipeline judges them (threshold.max_speed_mps), counts and reports what it refuses, and falls
/// back to the manual speed, the one rule for clips and flights alike. Thread-safe.
class LiveSensors {
public:
    using Clock = std::chrono::steady_clock;
    explicit LiveSensors(double speedTimeoutS) : m_timeoutS(speedTimeoutS) {}
    void speed(double mps);
    /// A reading outside its sensor's own [min, max] (or 0, or not finite) is refused and counted: it never culls.
    void range(const std::string& sensorId, double distanceM, double minM, double maxM);
    /// The speed if it is fresher than the timeout, and every sensor's latest reading with its age.
    pipeline::SensorInputs now() const;
    std::uint64_t rejected() const;

private:
    mutable std::mutex m_mutex;
    double m_timeoutS;
    double m_speed = 0;
    std::optional<Clock::time_point> m_speedAt;
    std::map<std::string, std::pair<double, Clock::time_point>> m_ranges;
    std::uint64_t m_rejected = 0;
};

/// DISTANCE_SENSOR type -> the culling filter's sensor id (1 = MAV_DISTANCE_SENSOR_ULTRASOUND, else time of flight).
std::string rangeSensorId(std::uint8_t mavDistanceSensorType);

struct FlightSettings {
    struct Head {
        std::string bundlePath, sourceUri;
    };
    std::vector<Head> heads;      ///< one bundle per camera, each looking where its sectors.mount_yaw_deg says
    std::string mavlinkUri;       ///< udp:HOST:PORT or serial:DEV:BAUD; empty: no link
    std::string recordMavlink;    ///< the bytes sent, as a .tlog
    std::string recordClip;       ///< head 0's raw stream with its inputs, as a clip folder
    std::int64_t frames = -1;     ///< per head; -1: until the sources end
    bool loop = false;            ///< a recording starts again when it ends
    bool pace = true;             ///< a recording flies at its frame times (a flight controller sees a camera's rate)
    /// Called once a head's fatal error stops the flight (fly sets the process's cancellation, which also ends
    /// waits that only it reaches: a GStreamer open, a paced sleep).
    std::function<void()> onFatal;
    static constexpr std::size_t kMaxHeads = 8;  ///< each has its own pipeline, matcher threads and capture thread
};

/// What a flight did, for its summary.
struct FlightReport {
    std::vector<std::int64_t> framesPerHead;
    std::uint64_t rangeReadingsRejected = 0;  ///< by LiveSensors (outside the sensor's own range)
    std::map<pipeline::RejectedInput, std::uint64_t> inputRejections;  ///< by the heads' pipelines
    LatencyStats latency;                     ///< capture to MAVLink sent
    std::optional<Status> recording;          ///< --record's end: its first write error, or ok
    std::int64_t framesRecorded = 0;
};

class Flight {
public:
    /// Called on a head's finish thread after its frame was sent (heads call it from their own threads).
    using FrameSent = std::function<void(const pipeline::FrameResult&, std::size_t head, const SentFrame&)>;
    /// Warnings and reopen notices, one line each (fly prints them on stderr).
    using Log = std::function<void(const std::string&)>;

    /// Reads and configures every bundle and opens every source, the link and the recordings before anything
    /// starts: a flight that cannot start leaves no recording, no half-written .tlog and no thread behind. The
    /// error names the bundle or source (a source of another image size than its bundle's is refused).
    static Result<std::unique_ptr<Flight>> prepare(const FlightSettings& settings, Log log = {});
    ~Flight();

    /// Flies until every head ended (its recording ended, --frames), stop(), the process's cancellation, or a fatal
    /// error (returned: it stops every head).
    Status fly(const FrameSent& onFrame = {});
    /// Thread-safe: every head finishes its frames in flight and fly() returns.
    void stop();
    bool stopped() const { return m_stop || cancel::requested(); }

    FlightReport report() const;
    std::size_t headCount() const { return m_heads.size(); }
    std::string headName(std::size_t head) const;
    /// The flight controller link (nullptr without one).
    mavlink::Link* link() { return m_out->link(); }

private:
    struct Head;
    Flight() = default;
    void flyHead(Head& head, const FrameSent& onFrame);
    void flyHeadUntilDone(Head& head, const FrameSent& onFrame);
    void receive();
    void fatal(Head& head, const std::string& why);

    FlightSettings m_settings;
    Log m_log;
    std::vector<std::unique_ptr<Head>> m_heads;
    std::unique_ptr<MavlinkOutput> m_out;
    std::unique_ptr<pipeline::ClipRecorder> m_recorder;
    Status m_recordStatus;  ///< the recording's end, once fly() returned
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_flown{false};
    std::mutex m_runningMutex;  ///< guards the heads' running engines, so stop() never reaches a destroyed one
};

}  // namespace parallax::flight
