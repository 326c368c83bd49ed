#include "pipeline/engine.hpp"

#include <chrono>
#include <thread>

#include "base/bounded_queue.hpp"
#include "pipeline/clip_recorder.hpp"

namespace parallax::pipeline {

struct Engine::Captured {
    StereoFrame frame;
    SensorInputs inputs;  ///< taken once, at capture: what the pipeline uses is what a recording keeps
    std::uint64_t seekEpoch = 0;
    bool warmUp = false;  ///< read before a seek's target only for the history it needs (MatchedFrame::warmUp)
};

namespace {

/// The exception boundary of every stage the loop calls: a throw (OpenCV, a decoder, a sink) becomes an error of
/// that frame instead of terminating the process from a worker thread.
template <class F>
auto guarded(const std::string& what, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const std::exception& e) {
        return Status::error(what + ": unexpected exception: " + e.what());
    } catch (...) {
        return Status::error(what + ": unexpected exception");
    }
}

std::string frameName(std::int64_t index) { return "frame " + std::to_string(index); }

}  // namespace

Engine::Engine(Pipeline& pipeline, capture::StereoSource& source, const capture::SensorTracks& tracks, Sink sink, Options options)
    : m_pipeline(pipeline), m_source(source), m_tracks(tracks), m_sink(std::move(sink)), m_options(std::move(options)) {
    // A recorder the caller owns (run, fly) is borrowed, not shared: the aliasing constructor owns nothing.
    if (m_options.recorder) m_recorder = std::shared_ptr<ClipRecorder>(std::shared_ptr<ClipRecorder>(), m_options.recorder);
}

Engine::~Engine() = default;

void Engine::stop() {
    m_stop = true;
    std::lock_guard lock(m_controlMutex);
    m_wake.notify_all();
}

void Engine::setPlaying(bool playing) {
    std::lock_guard lock(m_controlMutex);
    m_playing = playing;
    m_wake.notify_all();
}

void Engine::setSpeed(double factor) {
    std::lock_guard lock(m_controlMutex);
    m_speed = factor;
    // A faster speed takes effect at once, not after the old, longer period.
    m_nextDueNs = std::min(m_nextDueNs, steadyNowNs() + periodNs());
    m_wake.notify_all();
}

std::int64_t Engine::periodNs() const {
    const capture::SourceInfo& info = m_source.info();
    const double basePeriodS = info.fps > 0 && !info.live ? 1.0 / info.fps : 0.0;
    return m_speed > 0 ? static_cast<std::int64_t>(basePeriodS / m_speed * 1e9) : 0;
}

void Engine::seek(std::int64_t index) {
    std::lock_guard lock(m_controlMutex);
    m_seekTo = std::max<std::int64_t>(0, index);
    m_wake.notify_all();
}

void Engine::step() {
    std::lock_guard lock(m_controlMutex);
    ++m_stepRequests;
    m_wake.notify_all();
}

void Engine::refresh() {
    std::lock_guard lock(m_controlMutex);
    m_refreshRequested = true;
    m_wake.notify_all();
}

void Engine::setRecorder(std::shared_ptr<ClipRecorder> recorder) {
    std::lock_guard lock(m_controlMutex);
    m_recorder = std::move(recorder);
}

void Engine::abort(const std::string& error) {
    {
        std::lock_guard lock(m_errorMutex);
        if (m_error.empty()) m_error = error;
    }
    m_aborted = true;
    {
        std::lock_guard lock(m_controlMutex);
        m_wake.notify_all();
    }
    if (m_options.interactive && m_options.onError) {
        try {
            m_options.onError(error);
        } catch (...) {  // the error is kept for run()'s return either way
        }
    }
}

bool Engine::fail(const std::string& error) {
    if (m_options.interactive) {
        if (m_options.onError) m_options.onError(error);
        return false;
    }
    std::lock_guard lock(m_errorMutex);
    if (m_error.empty()) m_error = error;
    return true;
}

Engine::Action Engine::nextAction(std::int64_t& seekTo) {
    if (!m_options.interactive) return stopping() ? Action::Stop : Action::Read;
    std::unique_lock lock(m_controlMutex);
    for (;;) {
        if (stopping()) return Action::Stop;
        const std::int64_t now = steadyNowNs();
        // Refreshing a frame that is about to be replaced would only delay the new one.
        // A seek's history and its target are read one after the other, paused or not.
        const bool due = m_seekTo >= 0 || m_stepRequests > 0 || m_seekReadsLeft > 0 || (m_playing && now >= m_nextDueNs);
        if (due) {
            // A frame read now replaces the one on show, with the configuration now in force. Read as a seek's or a
            // replay's, the frames before it may have been judged under the old one: a replay follows once quiet.
            m_replayPending = m_refreshRequested && m_seekReadsLeft > 0;
            m_replayDueNs = now + kReplayQuietNs;
            m_refreshRequested = false;
            m_nextDueNs = now + periodNs();
            if (m_seekTo >= 0) {
                seekTo = std::exchange(m_seekTo, -1);
                return Action::Seek;
            }
            if (m_seekReadsLeft == 0 && m_stepRequests > 0) --m_stepRequests;
            return Action::Read;
        }
        if (m_refreshRequested) {
            m_refreshRequested = false;
            m_replayPending = true;
            m_replayDueNs = now + kReplayQuietNs;
            return Action::Refresh;
        }
        if (m_replayPending && !m_playing && now >= m_replayDueNs) {  // playing, the next frame comes anyway
            m_replayPending = false;
            return Action::Replay;
        }
        // Also wakes to notice the process's cancellation, which a signal handler cannot notify.
        std::int64_t waitNs = std::int64_t{cancel::kPollMs} * 1'000'000;
        if (m_playing) waitNs = std::min(waitNs, m_nextDueNs - now);
        else if (m_replayPending)
            waitNs = std::min(waitNs, m_replayDueNs - now);
        m_wake.wait_for(lock, std::chrono::nanoseconds(std::max<std::int64_t>(waitNs, 0)));
    }
}

Status Engine::seekWithHistory(std::int64_t target) {
    const std::int64_t from = std::max<std::int64_t>(0, target - m_pipeline.historyFrames());
    const Status s = guarded("seek to frame " + std::to_string(target), [&] { return m_source.seek(from); });
    if (s) m_seekReadsLeft = target - from + 1;
    return s;
}

std::optional<Engine::Captured> Engine::capture() {
    const capture::SourceInfo& info = m_source.info();
    for (;;) {
        std::int64_t seekTo = -1;
        const Action action = nextAction(seekTo);
        if (action == Action::Stop) return std::nullopt;
        if (action == Action::Refresh) {
            if (!m_onShow) continue;
            Captured again = *m_onShow;
            again.frame.captureNs = steadyNowNs();  // a frame processed again starts its latency now, not when it was read
            again.seekEpoch = m_seekEpoch;
            return again;
        }
        if (action == Action::Replay) {
            // After a change on the frame on show: the frames before it, then it once more, with the configuration
            // now in force. The refresh showed the change at once, but its k-of-n confirmation still counted the
            // frames before it as the old configuration judged them (a grid it no longer blocks stayed blocked).
            // Nothing in flight is stale: the refresh's result is still to be shown.
            if (!m_onShow || !info.seekable || m_pipeline.historyFrames() == 0) continue;
            const Status s = seekWithHistory(m_onShow->frame.index);
            if (!s && fail(s.message())) return std::nullopt;
            if (!s) continue;  // the refresh's result stands
            m_replaying = true;
        }
        if (action == Action::Seek) {
            // After a jump the frame shows what a run through the clip gives it, not its grids unknown until
            // confirmed.
            const Status s = seekWithHistory(seekTo);
            if (!s && fail(s.message())) return std::nullopt;
            if (!s) continue;  // the frames in flight are still the ones to show
            ++m_seekEpoch;
            m_readSinceRewind = 0;
            m_replaying = false;
        }
        if (m_options.maxFrames >= 0 && m_framesRead >= m_options.maxFrames) return std::nullopt;
        auto read = guarded("read", [&] { return m_source.read(); });
        if (!read) {
            // A frame of a seek's or a replay's that cannot be read still counts: the source has moved past it, and
            // the frame sought stays the one delivered.
            if (m_seekReadsLeft > 0 && --m_seekReadsLeft == 0) m_replaying = false;
            if (fail(read.error())) return std::nullopt;
            std::lock_guard lock(m_controlMutex);  // a failing device is not asked again at once
            m_nextDueNs = std::max(m_nextDueNs, steadyNowNs() + 100'000'000);
            continue;
        }
        if (!read->has_value()) {  // the end of the source
            m_seekReadsLeft = 0;
            m_replaying = false;
            // Loop only a source that gave a frame since it was last rewound: an empty one would spin.
            if (m_loop && info.seekable && info.frameCount != 1 && m_readSinceRewind > 0 && m_source.seek(0)) {
                m_readSinceRewind = 0;
                continue;
            }
            if (!m_options.interactive) return std::nullopt;
            {
                std::lock_guard lock(m_controlMutex);
                m_playing = false;  // the desk app waits for a seek or a step
            }
            if (m_options.onEnd) m_options.onEnd();
            continue;
        }
        Captured c{std::move(**read), {}, m_seekEpoch};
        stampCaptureIfUnknown(c.frame);  // a file: captured when read
        c.inputs = inputsAt(c.frame.timestampS);
        if (m_seekReadsLeft > 0 && --m_seekReadsLeft > 0) {  // not shown: neither recorded nor what a refresh redoes
            c.warmUp = true;
            return c;
        }
        if (m_replaying) {  // the frame on show once more: recorded already, read as it was
            m_replaying = false;
            m_onShow = std::make_unique<Captured>(c);
            return c;
        }
        std::shared_ptr<ClipRecorder> recorder;
        {
            std::lock_guard lock(m_controlMutex);
            recorder = m_recorder;
        }
        // Outside the lock: add() may wait for the writer, and a control call must never wait on it.
        if (recorder) recorder->add(c.frame, c.inputs);
        if (m_options.interactive) m_onShow = std::make_unique<Captured>(c);
        ++m_framesRead;
        ++m_readSinceRewind;
        return c;
    }
}

Status Engine::run() {
    const capture::SourceInfo info = m_source.info();
    m_pipeline.setSingleFrameSource(info.frameCount == 1);
    auto stale = [&](std::uint64_t epoch) { return epoch != m_seekEpoch; };
    auto match = [&](const Captured& c) {
        return guarded(frameName(c.frame.index) + ": match", [&] { return m_pipeline.match(c.frame, c.inputs); });
    };
    auto finishAndDeliver = [&](MatchedFrame&& m) -> bool {  // false: a failure that ends a batch run
        const std::string where = frameName(m.result.index);
        const bool warmUp = m.warmUp;
        auto r = guarded(where + ": finish", [&] { return m_pipeline.finish(std::move(m)); });
        if (!r) return !fail(r.error());
        if (warmUp) return true;
        r->latencyMs = msSince(r->captureNs);
        const Status delivered = guarded(where + ": output", [&] {
            m_sink(std::move(*r));
            return Status::ok();
        });
        if (!delivered) return !fail(delivered.message());
        ++m_done;
        return true;
    };

    // The outer exception boundary: what throws outside the stages (a callback, the loop's own bookkeeping) ends the
    // run with that error instead of std::terminate on a worker thread; every queue is still closed and drained.
    auto noThrow = [&](const char* where, auto&& body) {
        try {
            body();
        } catch (const std::exception& e) {
            abort(std::string(where) + ": unexpected exception: " + e.what());
        } catch (...) {
            abort(std::string(where) + ": unexpected exception");
        }
    };
    // A stopped desk app drops what is queued instead of finishing it (the window waits on it when it closes).
    auto dropOnStop = [&] { return m_options.interactive && stopping(); };

    if (!m_options.pipelined) {
        noThrow("engine", [&] {
            while (auto c = capture()) {
                if (stale(c->seekEpoch)) continue;
                auto m = match(*c);
                if (!m) {
                    if (fail(m.error())) break;
                    continue;
                }
                m->warmUp = c->warmUp;
                if (!finishAndDeliver(std::move(*m))) break;
            }
        });
    } else {
        // Frames reach the stages in order, so a failure at frame N leaves every frame before it to be finished, as
        // the serial loop does: a bad read ends capture only; a failed match skips the frames behind it; a failed
        // finish skips the frames behind it in both later stages. (Interactive runs skip only the failed frame.)
        std::atomic<bool> matchFailed{false}, finishFailed{false};
        using Queue = BoundedQueue<Captured>;
        Queue captured(2, info.live ? Queue::WhenFull::DropOldest : Queue::WhenFull::Wait);
        BoundedQueue<MatchedFrame> matched(1, BoundedQueue<MatchedFrame>::WhenFull::Wait);
        std::jthread captureThread([&] {
            noThrow("capture", [&] {
                while (!matchFailed && !finishFailed) {  // a stage that failed needs nothing new: capture stops too
                    auto c = capture();
                    if (!c || !captured.push(std::move(*c))) break;
                }
            });
            captured.close();
        });
        std::jthread finishThread([&] {
            noThrow("finish", [&] {
                while (auto m = matched.pop()) {
                    // Behind a failure, before a seek, or stopped: drain without work.
                    if (finishFailed || stale(m->seekEpoch) || dropOnStop()) continue;
                    if (!finishAndDeliver(std::move(*m))) finishFailed = true;
                }
            });
            while (matched.pop()) {  // after an exception: the matching side must never wait on a full queue
            }
        });
        // Matching on this thread: it overlaps with capture of frame N+1 and finishing of frame N-1.
        noThrow("match", [&] {
            while (auto c = captured.pop()) {
                if (matchFailed || finishFailed || stale(c->seekEpoch) || dropOnStop()) continue;
                auto m = match(*c);
                if (!m) {
                    if (fail(m.error())) matchFailed = true;
                    continue;
                }
                m->seekEpoch = c->seekEpoch;
                m->warmUp = c->warmUp;
                matched.push(std::move(*m));
            }
        });
        matched.close();
        while (captured.pop()) {  // after an exception: capture must never wait on a full queue (it stops: aborted)
        }
        captureThread.join();
        finishThread.join();
        m_dropped = captured.dropped();
    }
    std::lock_guard lock(m_errorMutex);
    return m_error.empty() ? Status::ok() : Status::error(m_error);
}

}  // namespace parallax::pipeline
