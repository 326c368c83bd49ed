#pragma once
/// Runner: drives a Pipeline over a source on its own thread, for the GUI (and later `fly`).
/// Playback of file sources is paced at the clip's frame rate; live sources run as fast as frames
/// come. Results go into a LatestSlot; the listener is told (on the worker thread) when one is new.
/// All public methods are thread-safe.
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "base/latest_slot.hpp"
#include "capture/sensor_tracks.hpp"
#include "pipeline/clip_recorder.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/sources.hpp"

namespace parallax::pipeline {

class Runner {
public:
    using Listener = std::function<void()>;

    Runner(OpenedSource source, const config::PipelineConfig& config, Listener listener);
    ~Runner();  ///< stops and joins the worker
    Runner(const Runner&) = delete;
    Runner& operator=(const Runner&) = delete;

    /// Takes effect from the next frame (the current one is recomputed); on failure the running config stays.
    Status applyConfig(const config::PipelineConfig& config);
    void setPlaying(bool playing);
    bool playing() const { return m_playing; }
    void setLoop(bool loop) { m_loop = loop; }
    /// Playback rate relative to the source's own frame rate (0: as fast as processing allows).
    void setSpeed(double factor) { m_speed = factor; }
    /// Shows frame `index` next (also while paused).
    void seek(std::int64_t index);
    /// Processes the next frame while paused.
    void step();
    /// Recomputes the current frame with the current config (after a parameter change while paused).
    void refresh();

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
    std::string lastError() const;
    std::uint64_t droppedResults() const { return m_results.dropped(); }

private:
    void loop();

    OpenedSource m_source;
    capture::SourceInfo m_info;
    Listener m_listener;
    mutable std::mutex m_mutex;  ///< guards everything below that is not atomic
    std::condition_variable m_wake;
    Pipeline m_pipeline;
    std::int64_t m_seekTo = -1;
    int m_stepRequests = 0;
    bool m_refresh = false;
    std::optional<StereoFrame> m_current;
    std::string m_lastError;
    std::atomic<bool> m_playing{true};
    std::atomic<bool> m_loop{true};
    std::atomic<double> m_speed{1.0};
    capture::SensorTracks m_tracks;  ///< the clip's telemetry and range tracks, when it has them
    std::atomic<bool> m_stop{false};
    LatestSlot<FrameResultPtr> m_results;
    std::shared_ptr<ClipRecorder> m_recorder;  ///< guarded by m_mutex (the worker adds through its own copy)
    std::thread m_thread;
};

}  // namespace parallax::pipeline
