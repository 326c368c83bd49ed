#include "engine/engine_bridge.hpp"

#include <QMetaObject>

namespace parallax::ui {

EngineBridge::EngineBridge(QObject* parent) : QObject(parent) {
    qRegisterMetaType<parallax::pipeline::FrameResultPtr>();
    m_coalesce.setSingleShot(true);
    connect(&m_coalesce, &QTimer::timeout, this, &EngineBridge::deliver);
    m_sinceDelivery.start();
}

EngineBridge::~EngineBridge() { m_runner.reset(); }

Status EngineBridge::open(const std::string& uri) {
    auto opened = pipeline::openAnySource(uri);
    if (!opened) return opened.status();
    m_runner.reset();  // joins the old worker before the new one starts
    m_runner = std::make_unique<pipeline::Runner>(std::move(*opened), m_config, [this] {
        // Worker thread: only flag and poke the GUI thread; never touch widgets here.
        if (!m_pending.exchange(true))
            QMetaObject::invokeMethod(this, [this] { scheduleDelivery(); }, Qt::QueuedConnection);
    }, m_playback);  // a new source starts in the toolbar's state (it played while the button said Play)
    m_uri = uri;
    return Status::ok();
}

Status EngineBridge::applyConfig(const config::PipelineConfig& config) {
    if (m_runner)
        if (Status s = m_runner->applyConfig(config); !s) return s;
    m_config = config;
    return Status::ok();
}

void EngineBridge::setPlaying(bool playing) {
    m_playback.playing = playing;
    if (m_runner) m_runner->setPlaying(playing);
}

void EngineBridge::setLoop(bool loop) {
    m_playback.loop = loop;
    if (m_runner) m_runner->setLoop(loop);
}

void EngineBridge::setSpeed(double factor) {
    m_playback.speed = factor;
    if (m_runner) m_runner->setSpeed(factor);
}

void EngineBridge::step() {
    if (m_runner) m_runner->step();
}

void EngineBridge::seek(qint64 index) {
    if (m_runner) m_runner->seek(index);
}

void EngineBridge::scheduleDelivery() {
    // At most ~30 repaints a second, but a result after a pause (a slider moved on a paused frame) is
    // drawn at once instead of waiting out a fixed interval.
    if (m_coalesce.isActive()) return;
    const qint64 wait = kMinDeliveryIntervalMs - m_sinceDelivery.elapsed();
    if (wait <= 0) deliver();
    else m_coalesce.start(static_cast<int>(wait));
}

void EngineBridge::deliver() {
    m_pending = false;
    m_sinceDelivery.restart();
    if (!m_runner) return;
    const QString error = QString::fromStdString(m_runner->lastError());
    if (!error.isEmpty() && error != m_lastError) Q_EMIT engineError(error);
    m_lastError = error;
    if (auto r = m_runner->takeLatest()) Q_EMIT resultReady(r);
    if (m_playback.playing && !m_runner->playing()) {
        m_playback.playing = false;
        Q_EMIT playingChanged(false);
    }
}

}  // namespace parallax::ui
