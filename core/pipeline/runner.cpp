#include "pipeline/runner.hpp"

#include <chrono>

namespace parallax::pipeline {

Runner::Runner(OpenedSource source, const config::PipelineConfig& config, Listener listener)
    : m_source(std::move(source)), m_info(m_source.source->info()), m_listener(std::move(listener)) {
    if (Status s = m_pipeline.configure(config, m_source.calibration); !s) m_lastError = s.message();
    m_pipeline.setSingleFrameSource(m_info.frameCount == 1);
    if (!m_source.clipDir.empty()) {  // a clip's speed and range tracks drive the threshold and the culling, as in `run`
        auto tracks = capture::SensorTracks::fromClip(m_source.clipDir);
        if (tracks) m_tracks = std::move(*tracks);
        else m_lastError = tracks.error();
    }
    m_thread = std::thread([this] { loop(); });
}

Runner::~Runner() {
    m_stop = true;
    m_wake.notify_all();
    if (m_thread.joinable()) m_thread.join();
}

Status Runner::applyConfig(const config::PipelineConfig& config) {
    // Pipeline::configure is thread-safe and all-or-nothing: the worker's next frame uses the new snapshot.
    if (Status s = m_pipeline.configure(config, m_source.calibration); !s) return s;
    refresh();
    return Status::ok();
}

void Runner::setPlaying(bool playing) {
    m_playing = playing;
    m_wake.notify_all();
}

void Runner::seek(std::int64_t index) {
    {
        std::lock_guard lock(m_mutex);
        m_seekTo = index;
    }
    m_wake.notify_all();
}

void Runner::step() {
    {
        std::lock_guard lock(m_mutex);
        ++m_stepRequests;
    }
    m_wake.notify_all();
}

void Runner::refresh() {
    {
        std::lock_guard lock(m_mutex);
        m_refresh = true;
    }
    m_wake.notify_all();
}

Status Runner::startRecording(const std::string& dir, const std::string& sourceUri) {
    std::lock_guard lock(m_mutex);
    if (m_recorder) return Status::error("already recording into " + m_recorder->dir());
    auto r = ClipRecorder::start(dir, {sourceUri, m_pipeline.config(), m_source.calibration});
    if (!r) return r.status();
    m_recorder = std::move(*r);
    return Status::ok();
}

Status Runner::stopRecording() {
    std::shared_ptr<ClipRecorder> r;
    {
        std::lock_guard lock(m_mutex);
        r = std::move(m_recorder);
    }
    // The worker may still hold a copy for the frame it is adding; finish() waits for the queue either way.
    return r ? r->finish() : Status::ok();
}

bool Runner::recording() const {
    std::lock_guard lock(m_mutex);
    return m_recorder != nullptr;
}

std::int64_t Runner::framesRecorded() const {
    std::lock_guard lock(m_mutex);
    return m_recorder ? m_recorder->framesQueued() : 0;
}

std::string Runner::lastError() const {
    std::lock_guard lock(m_mutex);
    return m_lastError;
}

void Runner::loop() {
    using Clock = std::chrono::steady_clock;
    auto nextDue = Clock::now();
    const double basePeriodS = m_info.fps > 0 && !m_info.live ? 1.0 / m_info.fps : 0.0;
    auto period = [&] {
        const double speed = m_speed;
        return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(speed > 0 ? basePeriodS / speed : 0.0));
    };
    while (!m_stop) {
        bool readNext = false, reprocess = false;
        {
            std::unique_lock lock(m_mutex);
            m_wake.wait_until(lock, m_playing ? nextDue : Clock::now() + std::chrono::milliseconds(200), [&] {
                return m_stop || m_seekTo >= 0 || m_stepRequests > 0 || m_refresh || (m_playing && Clock::now() >= nextDue);
            });
            if (m_stop) break;
            if (m_seekTo >= 0) {
                if (Status s = m_source.source->seek(m_seekTo); !s) m_lastError = s.message();
                m_seekTo = -1;
                readNext = true;
            } else if (m_stepRequests > 0) {
                --m_stepRequests;
                readNext = true;
            } else if (m_playing && Clock::now() >= nextDue) {
                readNext = true;
            }
            reprocess = m_refresh && !readNext;
            m_refresh = false;
        }
        if (readNext) {
            nextDue = Clock::now() + period();
            auto frame = m_source.source->read();
            if (!frame) {
                {
                    std::lock_guard lock(m_mutex);
                    m_lastError = frame.error();
                }
                if (m_listener) m_listener();
                continue;
            }
            if (!frame->has_value()) {
                if (m_loop && m_info.seekable && m_source.source->seek(0)) continue;
                m_playing = false;
                continue;
            }
            m_current = std::move(**frame);
            stampCaptureIfUnknown(*m_current);  // a file: captured when read
            std::shared_ptr<ClipRecorder> recorder;
            {
                std::lock_guard lock(m_mutex);
                recorder = m_recorder;
            }
            // Outside the lock: add() may wait for the writer, and the GUI thread must never wait on it.
            if (recorder) recorder->add(*m_current, sensorInputsAt(m_tracks, m_current->timestampS));
        }
        if ((readNext || reprocess) && m_current) {
            // A held frame processed again (a parameter changed) starts its latency now, not when it was read.
            if (reprocess) m_current->captureNs = steadyNowNs();
            auto result = m_pipeline.process(*m_current, sensorInputsAt(m_tracks, m_current->timestampS));
            if (!result) {
                {
                    std::lock_guard lock(m_mutex);
                    m_lastError = result.error();
                }
                if (m_listener) m_listener();
                continue;
            }
            {
                std::lock_guard lock(m_mutex);
                m_lastError.clear();
            }
            result->latencyMs = msSince(result->captureNs);
            m_results.put(std::make_shared<const FrameResult>(std::move(*result)));
            if (m_listener) m_listener();
        }
    }
}

}  // namespace parallax::pipeline
