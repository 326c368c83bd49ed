#include "main_window/main_window.hpp"

#include <QDateTime>
#include <QFileDialog>
#include <QGridLayout>
#include <QInputDialog>
#include <QMenuBar>
#include <QMessageBox>
#include <QStatusBar>
#include <QToolBar>
#include <cmath>

#include "config/config_io.hpp"
#include "stereo/disparity_colormap.hpp"
#include "views2d/image_view.hpp"
#include "views2d/mat_qimage.hpp"

namespace parallax::ui {

MainWindow::MainWindow(EngineBridge& engine, QWidget* parent) : QMainWindow(parent), m_engine(engine) {
    setWindowTitle("Parallax");
    auto* central = new QWidget(this);
    auto* grid = new QGridLayout(central);
    grid->setContentsMargins(2, 2, 2, 2);
    grid->setSpacing(2);
    m_leftView = new ImageView("Left (rectified)", central);
    m_rightView = new ImageView("Right (rectified)", central);
    m_disparityView = new ImageView("Disparity", central);
    grid->addWidget(m_leftView, 0, 0);
    grid->addWidget(m_rightView, 0, 1);
    grid->addWidget(m_disparityView, 1, 0, 1, 2);
    grid->setRowStretch(1, 1);
    setCentralWidget(central);

    m_frameLabel = new QLabel(this);
    m_statsLabel = new QLabel(this);
    m_hoverLabel = new QLabel(this);
    statusBar()->addWidget(m_frameLabel);
    statusBar()->addWidget(m_statsLabel);
    statusBar()->addPermanentWidget(m_hoverLabel);

    buildActions();
    for (ImageView* v : {m_leftView, m_rightView, m_disparityView}) connect(v, &ImageView::hovered, this, &MainWindow::showHover);
    connect(&m_engine, &EngineBridge::resultReady, this, &MainWindow::showResult);
    connect(&m_engine, &EngineBridge::engineError, this, &MainWindow::showError);
    resize(1100, 800);
}

void MainWindow::buildActions() {
    QMenu* file = menuBar()->addMenu("&File");
    file->addAction("Open &source...", this, [this] {
        bool ok = false;
        const QString uri = QInputDialog::getText(this, "Open source", "Source URI (sample:, seq:L,R, video:PATH, v4l2:/dev/video0, gst:...)",
                                                  QLineEdit::Normal, QString::fromStdString(m_engine.sourceUri()), &ok);
        if (ok && !uri.isEmpty()) openSource(uri);
    }, QKeySequence::Open);
    file->addAction("Load &config...", this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, "Load config", {}, "YAML config (*.yaml *.yml)");
        if (!path.isEmpty()) loadConfig(path);
    });
    file->addAction("&Save config...", this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, "Save config", "parallax.yaml", "YAML config (*.yaml)");
        if (path.isEmpty()) return;
        if (Status s = config::saveConfigFile(m_engine.config(), path.toStdString()); !s)
            QMessageBox::warning(this, "Save config", QString::fromStdString(s.message()));
    }, QKeySequence::Save);
    file->addSeparator();
    file->addAction("&Quit", this, &QWidget::close, QKeySequence::Quit);

    QToolBar* bar = addToolBar("Playback");
    bar->setObjectName("playback");
    m_playAction = bar->addAction("Pause");
    m_playAction->setCheckable(true);
    m_playAction->setChecked(true);
    m_playAction->setShortcut(Qt::Key_Space);
    connect(m_playAction, &QAction::toggled, this, [this](bool playing) {
        m_playAction->setText(playing ? "Pause" : "Play");
        m_engine.setPlaying(playing);
    });
    QAction* step = bar->addAction("Step");
    step->setShortcut(Qt::Key_Period);
    connect(step, &QAction::triggered, this, [this] {
        m_playAction->setChecked(false);
        m_engine.step();
    });
    m_frameSlider = new QSlider(Qt::Horizontal, this);
    m_frameSlider->setMinimumWidth(300);
    bar->addWidget(m_frameSlider);
    connect(m_frameSlider, &QSlider::sliderMoved, this, [this](int v) { m_engine.seek(v); });
}

void MainWindow::updateSourceControls() {
    const pipeline::Runner* r = m_engine.runner();
    const bool seekable = r && r->sourceInfo().seekable && r->sourceInfo().frameCount > 0;
    m_frameSlider->setEnabled(seekable);
    if (seekable) m_frameSlider->setRange(0, static_cast<int>(r->sourceInfo().frameCount - 1));
}

bool MainWindow::openSource(const QString& uri) {
    if (Status s = m_engine.open(uri.toStdString()); !s) {
        showError(QString::fromStdString(s.message()));
        return false;
    }
    setWindowTitle("Parallax - " + uri);
    updateSourceControls();
    return true;
}

bool MainWindow::loadConfig(const QString& path) {
    const auto loaded = config::loadConfigFile(path.toStdString());
    if (!loaded.config) {
        showError("Config not applied (the previous one stays in force):\n" + QString::fromStdString(loaded.report()));
        return false;
    }
    if (Status s = m_engine.applyConfig(*loaded.config); !s) {
        showError(QString::fromStdString(s.message()));
        return false;
    }
    statusBar()->showMessage("loaded " + path, 5000);
    return true;
}

void MainWindow::showResult(const pipeline::FrameResultPtr& r) {
    m_current = r;
    m_leftView->setImage(toQImage(r->rectifiedLeft));
    m_rightView->setImage(toQImage(r->rectifiedRight));
    m_disparityView->setImage(toQImage(stereo::colorizeDisparity(r->disparity)));
    ++m_framesShown;
    const qint64 now = QDateTime::currentMSecsSinceEpoch();
    if (m_lastShownMs > 0) {
        const double fps = 1000.0 / std::max<qint64>(1, now - m_lastShownMs);
        m_fpsEstimate = m_fpsEstimate > 0 ? 0.9 * m_fpsEstimate + 0.1 * fps : fps;
    }
    m_lastShownMs = now;
    const auto* runner = m_engine.runner();
    const auto count = runner ? runner->sourceInfo().frameCount : -1;
    m_frameLabel->setText(QString("frame %1%2").arg(r->index).arg(count > 0 ? QString(" / %1").arg(count - 1) : QString()));
    m_statsLabel->setText(QString("%1: %2 ms  |  %3 frames/s shown").arg(QString::fromStdString(r->matcherName)).arg(r->totalMs, 0, 'f', 1)
                              .arg(m_fpsEstimate, 0, 'f', 1));
    if (!m_frameSlider->isSliderDown()) {
        const QSignalBlocker block(m_frameSlider);
        m_frameSlider->setValue(static_cast<int>(r->index));
    }
}

void MainWindow::showHover(QPoint p) {
    if (!m_current || p.x() < 0 || p.y() >= m_current->disparity.disparity16.rows || p.x() >= m_current->disparity.disparity16.cols) {
        m_hoverLabel->clear();
        return;
    }
    const auto d16 = m_current->disparity.disparity16.at<std::int16_t>(p.y(), p.x());
    QString text = QString("(%1, %2)  ").arg(p.x()).arg(p.y());
    if (d16 == stereo::kInvalidDisparity) {
        text += "no disparity";
    } else {
        const double d = d16 / static_cast<double>(stereo::kDisparityScale);
        text += QString("disparity %1 px").arg(d, 0, 'f', 2);
        if (d > 0) text += QString(", depth %1 m").arg(m_current->focalPx * m_current->baselineM / d, 0, 'f', 2);
    }
    m_hoverLabel->setText(text);
}

void MainWindow::showError(const QString& message) { statusBar()->showMessage("error: " + message, 10000); }

}  // namespace parallax::ui
