#pragma once
/// Runner: the desk app's handle on the one frame loop. It owns what a GUI session needs around an
/// interactive Engine (the opened source, a Pipeline, the clip's tracks, a recording) and runs the engine
/// on its own thread, so the desk app schedules, paces, pipelines and processes frames exactly as `run` and
/// `fly` do. Results go into a LatestSlot; the listener is told (on an engine thread) when one is new.
/// All public methods are thread-safe.
#include <atomic>
#include <functional>
#include <mutex>
#include <thread>

#include "base/latest_slot.hpp"
#include "capture/sensor_tracks.hpp"
#include "pipeline/clip_recorder.hpp"
#include "pipeline/engine.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/sources.hpp"

namespace parallax::pipeline {

/// The desk app's playback controls, which a newly opened source starts in.
struct Playback {
    bool playing = true;
    bool loop = true;
    double speed = 1.0;  ///< relative to the source's frame rate; 0: as fast as processing allows
};

class Runner {
public:
    using Listener = std::function<void()>;

    Runner(OpenedSource source, const config::PipelineConfig& config, Listener listener, Playback playback = {});
    ~Runner();  ///< stops and joins the engine
    Runner(const Runner&) = delete;
    Runner& operator=(const Runner&) = delete;

    /// Takes effect from the next frame (the current one is recomputed); on failure the running config stays.
    Status applyConfig(const config::PipelineConfig& config);
    void setPlaying(bool playing) { m_engine->setPlaying(playing); }
    /// False also once a clip ended without looping.
    bool playing() const { return m_engine->playing(); }
    void setLoop(bool loop) { m_engine->setLoop(loop); }
    /// Playback rate relative to the source's own frame rate (0: as fast as processing allows).
    void setSpeed(double factor) { m_engine->setSpeed(factor); }
    /// Shows frame `index` next (also while paused).
    void seek(std::int64_t index) { m_engine->seek(index); }
    /// Processes the next frame while paused.
    void step() { m_engine->step(); }
    /// Recomputes the current frame with the current config (after a parameter change while paused).
    void refresh() { m_engine->refresh(); }

    /// Records every frame read from now on into a new clip folder (see ClipRecorder); fails when one is running.
    Status startRecording(const std::string& dir, const std::string& sourceUri);
    /// Stops and finishes the recording; returns its first write error. No-op when none runs.
    Status stopRecording();
    bool recording() const;
    std::int64_t framesRecorded() const;

    FrameResultPtr takeLatest() { return m_results.take().value_or(nullptr); }
    const capture::SourceInfo& sourceInfo() const { return m_info; }
    const calib::StereoCalibration& calibration() const { return m_source.calibration; }
    /// No calibration was found: a nominal rectified camera is assumed, so depths are not metres.
    bool calibrationIsNominal() const { return m_source.calibrationIsNominal; }
    /// The latest error (a failed frame, read or configuration); cleared by the next good frame.
    std::string lastError() const;
    std::uint64_t droppedResults() const { return m_results.dropped(); }
    std::uint64_t framesDone() const { return m_engine->framesDone(); }

private:
    void setError(const std::string& error);

    OpenedSource m_source;
    capture::SourceInfo m_info;
    Listener m_listener;
    Pipeline m_pipeline;
    capture::SensorTracks m_tracks;  ///< the clip's telemetry and range tracks, when it has them
    LatestSlot<FrameResultPtr> m_results;
    mutable std::mutex m_mutex;  ///< guards m_lastError and m_recorder
    std::string m_lastError;
    std::shared_ptr<ClipRecorder> m_recorder;
    std::unique_ptr<Engine> m_engine;
    std::jthread m_thread;  ///< runs m_engine; declared last: joined first
};

}  // namespace parallax::pipeline
