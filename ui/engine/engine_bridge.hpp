#pragma once
/// EngineBridge: the one place the UI touches the engine's threads. It owns a pipeline::Runner and
/// turns "a result is ready" (worker thread) into a coalesced resultReady signal on the GUI thread,
/// at most ~30 times a second (at once after a pause); only the newest result is delivered.
#include <QObject>
#include <QElapsedTimer>
#include <QTimer>
#include <atomic>
#include <memory>

#include "pipeline/runner.hpp"

namespace parallax::ui {

class EngineBridge : public QObject {
    Q_OBJECT
public:
    explicit EngineBridge(QObject* parent = nullptr);
    ~EngineBridge() override;

    /// Opens a source URI (sample:, seq:, v4l2:, ...; a calibration and a self mask travel in it as ?calibration= and
    /// ?self_mask=); on failure the current source keeps running.
    Status open(const std::string& uri);
    Status applyConfig(const config::PipelineConfig& config);
    const config::PipelineConfig& config() const { return m_config; }
    pipeline::Runner* runner() const { return m_runner.get(); }
    std::string sourceUri() const { return m_uri; }

    /// The playback state a newly opened source starts in, and the running one follows.
    const pipeline::Playback& playback() const { return m_playback; }

public Q_SLOTS:
    void setPlaying(bool playing);
    void setLoop(bool loop);
    void setSpeed(double factor);
    void step();
    void seek(qint64 index);

Q_SIGNALS:
    void resultReady(parallax::pipeline::FrameResultPtr result);
    void engineError(QString message);
    /// The engine paused by itself (the clip ended without looping).
    void playingChanged(bool playing);

private:
    void scheduleDelivery();
    void deliver();
    static constexpr qint64 kMinDeliveryIntervalMs = 33;

    std::unique_ptr<pipeline::Runner> m_runner;
    config::PipelineConfig m_config;
    pipeline::Playback m_playback;
    std::string m_uri;
    std::atomic<bool> m_pending{false};
    QTimer m_coalesce;
    QElapsedTimer m_sinceDelivery;
    QString m_lastError;
};

}  // namespace parallax::ui

Q_DECLARE_METATYPE(parallax::pipeline::FrameResultPtr)
