#pragma once
/// MainWindow: the tuning and review window. Shows the rectified views and the disparity of the
/// newest result, with playback controls and pixel read-outs. It never processes images itself.
#include <QLabel>
#include <QMainWindow>
#include <QSlider>

#include "engine/engine_bridge.hpp"

namespace parallax::ui {

class ImageView;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(EngineBridge& engine, QWidget* parent = nullptr);

    /// Opens a source; errors are shown and the current source keeps running. Returns success.
    bool openSource(const QString& uri);
    /// Loads a YAML config strictly; on any problem nothing is applied and the report is shown.
    bool loadConfig(const QString& path);
    /// Pauses playback and shows frame `index`.
    void showFramePaused(qint64 index);
    std::int64_t framesShown() const { return m_framesShown; }
    ImageView* disparityView() const { return m_disparityView; }
    ImageView* obstacleView() const { return m_obstacleView; }

private Q_SLOTS:
    void showResult(const parallax::pipeline::FrameResultPtr& result);
    void showHover(QPoint pixel);
    void showError(const QString& message);

private:
    void buildActions();
    void updateSourceControls();

    EngineBridge& m_engine;
    ImageView* m_leftView = nullptr;
    ImageView* m_rightView = nullptr;
    ImageView* m_disparityView = nullptr;
    ImageView* m_obstacleView = nullptr;
    QSlider* m_frameSlider = nullptr;
    QLabel* m_frameLabel = nullptr;
    QLabel* m_statsLabel = nullptr;
    QLabel* m_hoverLabel = nullptr;
    QAction* m_playAction = nullptr;
    pipeline::FrameResultPtr m_current;
    std::int64_t m_framesShown = 0;
    double m_fpsEstimate = 0;
    qint64 m_lastShownMs = 0;
};

}  // namespace parallax::ui
