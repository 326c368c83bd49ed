#pragma once
/// Engine: the one frame loop. `run`, `fly`, `bench --pipeline`, the desk app (through Runner) and the frame
/// export all drive a Pipeline through it, so a frame is read, given its sensor inputs, recorded and processed
/// the same way everywhere:
///   capture thread:  [wait for play/step/seek/refresh] -> read -> sensor inputs (once, at capture) -> record
///   caller's thread: match (with the matcher's own band threads)
///   finish thread:   filter -> obstacles -> sink
/// Two frames are in flight: while frame N is matched, frame N-1 is finished. Live sources drop the oldest
/// waiting frame instead of adding latency (counted); files drop nothing. Results reach the sink in frame
/// order, on the finish thread. Parameter changes go through Pipeline::configure() from any thread and apply
/// at the next frame's match.
///
/// Batch use (run, fly) plays the source once to its end. Interactive use (the desk app) also paces files at
/// their frame rate times a speed, pauses, steps, seeks, loops, re-runs the frame on show after a parameter
/// change, and keeps going after a failed frame (reported through onError) until stop().
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>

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
        std::int64_t maxFrames = -1;  ///< -1: until the source ends (counts frames read, refreshes excluded)
        bool pipelined = true;        ///< false: one frame at a time on the caller's thread (for comparison)
        /// Live sensor inputs (e.g. from MAVLink) at a frame's time; when set, the clip's tracks are not used.
        std::function<SensorInputs(double timestampS)> sensors;
        /// When set, every captured frame (also those a live queue drops before processing) is recorded.
        /// The desk app starts and stops recordings while running: setRecorder().
        ClipRecorder* recorder = nullptr;
        /// The desk app's loop: paced, controllable, and a failed frame is reported and skipped instead of
        /// ending the run. run() then returns only after stop() (or the process's cancellation).
        bool interactive = false;
        /// Interactive only: a read or frame error, on the thread it happened on.
        std::function<void(const std::string&)> onError;
        /// Interactive only: the source ended without looping and playback paused (on the capture thread).
        std::function<void()> onEnd;
    };

    Engine(Pipeline& pipeline, capture::StereoSource& source, const capture::SensorTracks& tracks, Sink sink, Options options);
    ~Engine();
    Engine(const Engine&) = delete;
    Engine& operator=(const Engine&) = delete;

    /// Blocks until the source ends, maxFrames were done, stop() was called, or an error (returned).
    /// Frames already read are finished and delivered before it returns (batch use; a stopped desk app drops them).
    Status run();
    /// Thread-safe (not from a signal handler: it takes a lock to wake the capture thread). The process's cancellation (cancel::request(), what parallax-cli's SIGINT/SIGTERM handler
    /// sets) stops every engine the same way within cancel::kPollMs.
    void stop();

    // Playback controls (thread-safe; effective in interactive mode, where the capture thread waits for them).
    void setPlaying(bool playing);
    bool playing() const { return m_playing; }
    /// At the end of a seekable source, start again from frame 0 (a one-frame source is never looped: it would
    /// only process the same pair again and again).
    void setLoop(bool loop) { m_loop = loop; }
    /// Playback rate relative to the source's own frame rate (0: as fast as processing allows).
    void setSpeed(double factor);
    /// Shows frame `index` next (also while paused); frames read before the seek and not yet matched are dropped.
    /// The frames before it that its result depends on (Pipeline::historyFrames) are processed first, not delivered.
    void seek(std::int64_t index);
    /// Reads and processes the next frame (meant for while paused).
    void step();
    /// Processes the frame on show again with the configuration now in force (after a parameter change). Where its
    /// result depends on the frames before it (Pipeline::historyFrames), those are processed again next and the frame
    /// once more, delivered a second time: the first result shows the change at once, the second what a run through
    /// the clip with the new configuration gives (a change during a replay gets a replay of its own).
    void refresh();
    /// Records every frame read from now on (nullptr: none). The recorder may still receive the frame being read.
    void setRecorder(std::shared_ptr<ClipRecorder> recorder);

    std::uint64_t framesDone() const { return m_done; }
    std::uint64_t framesDropped() const { return m_dropped; }

private:
    struct Captured;
    enum class Action { Stop, Read, Seek, Refresh, Replay };

    bool stopping() const { return m_stop || m_aborted || cancel::requested(); }
    SensorInputs inputsAt(double t) const { return m_options.sensors ? m_options.sensors(t) : sensorInputsAt(m_tracks, t); }
    Action nextAction(std::int64_t& seekTo);
    /// Moves the source to the frames `target`'s result depends on (Pipeline::historyFrames), so that they and then
    /// the target are read next (m_seekReadsLeft); the error names the target.
    Status seekWithHistory(std::int64_t target);
    /// The capture side: the next frame to process, or nullopt when capture ends. Errors go to fail().
    std::optional<Captured> capture();
    /// A failed read or stage. Batch: the first error is kept for run() and true is returned (stop);
    /// interactive: it is reported through onError and false is returned (go on).
    bool fail(const std::string& error);
    /// Something threw outside the stages: the run ends with this error (also interactive: it is reported too).
    void abort(const std::string& error);
    std::int64_t periodNs() const;  ///< between paced reads, from the source's rate and the speed (under m_controlMutex)
    void deliver(Result<FrameResult>&& r);

    Pipeline& m_pipeline;
    capture::StereoSource& m_source;
    const capture::SensorTracks& m_tracks;
    Sink m_sink;
    Options m_options;
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_aborted{false};
    std::atomic<std::uint64_t> m_done{0};
    std::atomic<std::uint64_t> m_dropped{0};

    // Capture-side state; the controls below are guarded by m_controlMutex (the seek and replay bookkeeping,
    // m_seekReadsLeft and the m_replay* members, is the capture thread's alone).
    mutable std::mutex m_controlMutex;
    std::condition_variable m_wake;
    std::atomic<bool> m_playing{true};
    std::atomic<bool> m_loop{false};
    double m_speed = 1.0;
    std::int64_t m_seekTo = -1;
    int m_stepRequests = 0;
    bool m_refreshRequested = false;
    bool m_replayPending = false;  ///< after a refresh: replay the frames before the one on show (Action::Replay)
    /// The replay waits until no change came for this long: while a slider is dragged each change is shown at once
    /// (a replay in flight delayed the next change's result: slider -> redrawn 34 -> 87 ms), and the replay then
    /// gives the settled configuration's result.
    static constexpr std::int64_t kReplayQuietNs = 150'000'000;
    std::int64_t m_replayDueNs = 0;
    bool m_replaying = false;  ///< the reads m_seekReadsLeft counts are a replay's, not a seek's
    std::shared_ptr<ClipRecorder> m_recorder;
    std::int64_t m_framesRead = 0;
    /// A seek's frames still to read: the history its target depends on (Pipeline::historyFrames), then the target.
    std::int64_t m_seekReadsLeft = 0;
    std::int64_t m_readSinceRewind = 0;  ///< a looping source that gives nothing is not rewound again and again
    std::int64_t m_nextDueNs = 0;
    std::unique_ptr<Captured> m_onShow;  ///< interactive: the last frame read, for refresh()
    std::atomic<std::uint64_t> m_seekEpoch{0};  ///< frames captured before the latest seek are stale

    std::mutex m_errorMutex;
    std::string m_error;  ///< batch: the first error
};

}  // namespace parallax::pipeline
