#pragma once
/// Engine: runs a Pipeline over a source with a capture thread and two frames in flight: while frame N
/// is matched (on the caller's thread, with the matcher's own band threads), frame N-1 is filtered and
/// turned into obstacles on a second thread. Live sources drop the oldest waiting frame instead of
/// adding latency (counted); files drop nothing. Results reach the sink in frame order, on the finish
/// thread. Parameter changes go through Pipeline::configure() from any thread and apply at the next
/// frame's match.
#include <atomic>
#include <functional>

#include "base/cancel.hpp"
#include "capture/sensor_tracks.hpp"
#include "capture/stereo_source.hpp"
#include "pipeline/pipeline.hpp"

namespace parallax::pipeline {

class ClipRecorder;

class Engine {
public:
    using Sink = std::function<void(FrameResult&&)>;

    struct Options {
        std::int64_t maxFrames = -1;  ///< -1: until the source ends
        bool pipelined = true;        ///< false: one frame at a time on the caller's thread (for comparison)
        /// Live sensor inputs (e.g. from MAVLink) at a frame's time; when set, the clip's tracks are not used.
        std::function<SensorInputs(double timestampS)> sensors;
        /// When set, every captured frame (also those a live queue drops before processing) is recorded.
        ClipRecorder* recorder = nullptr;
    };

    Engine(Pipeline& pipeline, capture::StereoSource& source, const capture::SensorTracks& tracks, Sink sink, Options options);

    /// Blocks until the source ends, maxFrames were done, stop() was called, or an error (returned).
    Status run();
    /// Thread-safe, async-signal-safe: the engine finishes the frames in flight and returns. The process's
    /// cancellation (cancel::request(), what parallax-cli's SIGINT/SIGTERM handler sets) stops every engine the same way.
    void stop() { m_stop = true; }

    std::uint64_t framesDone() const { return m_done; }
    std::uint64_t framesDropped() const { return m_dropped; }

private:
    bool stopping() const { return m_stop || cancel::requested(); }
    SensorInputs inputsAt(double t) const { return m_options.sensors ? m_options.sensors(t) : sensorInputsAt(m_tracks, t); }

    Pipeline& m_pipeline;
    capture::StereoSource& m_source;
    const capture::SensorTracks& m_tracks;
    Sink m_sink;
    Options m_options;
    std::atomic<bool> m_stop{false};
    std::atomic<std::uint64_t> m_done{0};
    std::atomic<std::uint64_t> m_dropped{0};
};

}  // namespace parallax::pipeline
