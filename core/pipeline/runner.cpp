#include "pipeline/runner.hpp"

namespace parallax::pipeline {

Runner::Runner(OpenedSource source, const config::PipelineConfig& config, Listener listener, Playback playback)
    : m_source(std::move(source)), m_info(m_source.source->info()), m_listener(std::move(listener)) {
    if (Status s = m_pipeline.configure(config, m_source.calibration); !s) m_lastError = s.message();
    if (!m_source.clipDir.empty()) {  // a clip's speed and range tracks drive the threshold and the culling, as in `run`
        auto tracks = capture::SensorTracks::fromClip(m_source.clipDir);
        if (tracks) m_tracks = std::move(*tracks);
        else m_lastError = tracks.error();
    }
    Engine::Options options;
    options.interactive = true;
    options.onError = [this](const std::string& e) {
        setError(e);
        if (m_listener) m_listener();
    };
    options.onEnd = [this] {
        if (m_listener) m_listener();  // playing() turned false: the desk app's Play button follows
    };
    m_engine = std::make_unique<Engine>(m_pipeline, *m_source.source, m_tracks, [this](FrameResult&& r) {
        {
            std::lock_guard lock(m_mutex);
            m_lastError.clear();
        }
        m_results.put(std::make_shared<const FrameResult>(std::move(r)));
        if (m_listener) m_listener();
    }, std::move(options));
    m_engine->setPlaying(playback.playing);
    m_engine->setLoop(playback.loop);
    m_engine->setSpeed(playback.speed);
    m_thread = std::jthread([this] { (void)m_engine->run(); });  // interactive: errors went to onError
}

Runner::~Runner() {
    m_engine->stop();
    if (m_thread.joinable()) m_thread.join();
}

void Runner::setError(const std::string& error) {
    std::lock_guard lock(m_mutex);
    m_lastError = error;
}

Status Runner::applyConfig(const config::PipelineConfig& config) {
    // Pipeline::configure is thread-safe and all-or-nothing: the engine's next frame uses the new snapshot.
    if (Status s = m_pipeline.configure(config, m_source.calibration); !s) return s;
    m_engine->refresh();
    return Status::ok();
}

Status Runner::startRecording(const std::string& dir, const std::string& sourceUri) {
    std::lock_guard lock(m_mutex);
    if (m_recorder) return Status::error("already recording into " + m_recorder->dir());
    auto r = ClipRecorder::start(dir, {sourceUri, m_pipeline.config(), m_source.calibration});
    if (!r) return r.status();
    m_recorder = std::move(*r);
    m_engine->setRecorder(m_recorder);
    return Status::ok();
}

Status Runner::stopRecording() {
    std::shared_ptr<ClipRecorder> r;
    {
        std::lock_guard lock(m_mutex);
        r = std::move(m_recorder);
    }
    if (!r) return Status::ok();
    m_engine->setRecorder(nullptr);
    // The engine may still hold a copy for the frame it is adding; finish() waits for the queue either way.
    return r->finish();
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

}  // namespace parallax::pipeline
