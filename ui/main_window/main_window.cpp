#include "main_window/main_window.hpp"

#include <QDateTime>
#include <QFileDialog>
#include <QGridLayout>
#include <QInputDialog>
#include <QMenuBar>
#include <QMessageBox>
#include <QStatusBar>
#include <QToolBar>
#include <QPainter>
#include <cmath>
#include <map>

#include "config/config_io.hpp"
#include "stereo/disparity_colormap.hpp"
#include "views2d/image_view.hpp"
#include "views2d/mat_qimage.hpp"

namespace parallax::ui {
namespace {

QColor idColour(int id) { return QColor::fromHsv((id * 67) % 360, 200, 255); }

/// The connected components of the obstacle mask, one colour per obstacle id, over a dimmed left view.
QImage labelImage(const pipeline::FrameResult& r) {
    QImage base = toQImage(r.rectifiedLeft).convertToFormat(QImage::Format_RGB32);
    if (r.labels.empty()) return base;
    std::map<int, QColor> colourOfLabel;
    for (const auto& o : r.obstacles) {
        // The obstacle's label is the label under its member pixels: find one inside its bounding box.
        for (int y = o.bbox.y; y < o.bbox.y + o.bbox.height && !colourOfLabel.count(o.id); ++y)
            for (int x = o.bbox.x; x < o.bbox.x + o.bbox.width; ++x)
                if (const int l = r.labels.at<int>(y, x); l > 0 && r.obstacleMask.at<std::uint8_t>(y, x)) {
                    colourOfLabel[l] = idColour(o.id);
                    break;
                }
    }
    for (int y = 0; y < base.height(); ++y) {
        auto* line = reinterpret_cast<QRgb*>(base.scanLine(y));
        const int* l = r.labels.ptr<int>(y);
        for (int x = 0; x < base.width(); ++x) {
            const QColor c(line[x]);
            if (l[x] > 0) {
                const auto it = colourOfLabel.find(l[x]);
                line[x] = (it != colourOfLabel.end() ? it->second : QColor(128, 128, 128)).rgb();
            } else {
                line[x] = qRgb(c.red() / 3, c.green() / 3, c.blue() / 3);
            }
        }
    }
    return base;
}

/// Sphere circles with id and nearest distance, as the design draws them.
QImage withObstacles(QImage image, const pipeline::FrameResult& r) {
    if (r.obstacles.empty()) return image;
    image = image.convertToFormat(QImage::Format_RGB32);
    QPainter p(&image);
    p.setRenderHint(QPainter::Antialiasing);
    QFont f = p.font();
    f.setPixelSize(std::max(9, image.height() / 24));
    p.setFont(f);
    for (const auto& o : r.obstacles) {
        p.setPen(QPen(idColour(o.id), std::max(1, image.width() / 320)));
        p.drawEllipse(QPointF(o.center2d.x, o.center2d.y), o.radius2d, o.radius2d);
        p.drawText(QPointF(o.center2d.x - o.radius2d, o.center2d.y - o.radius2d - 2),
                   QString("#%1 %2 m").arg(o.id).arg(o.nearestM, 0, 'f', 1));
    }
    return image;
}

}  // namespace

MainWindow::MainWindow(EngineBridge& engine, QWidget* parent) : QMainWindow(parent), m_engine(engine) {
    setWindowTitle("Parallax");
    auto* central = new QWidget(this);
    auto* grid = new QGridLayout(central);
    grid->setContentsMargins(2, 2, 2, 2);
    grid->setSpacing(2);
    m_leftView = new ImageView("Left (rectified)", central);
    m_rightView = new ImageView("Right (rectified)", central);
    m_disparityView = new ImageView("Disparity (filtered)", central);
    m_obstacleView = new ImageView("Obstacles (nearer than the look-ahead distance)", central);
    grid->addWidget(m_leftView, 0, 0);
    grid->addWidget(m_rightView, 0, 1);
    grid->addWidget(m_disparityView, 1, 0);
    grid->addWidget(m_obstacleView, 1, 1);
    setCentralWidget(central);

    m_frameLabel = new QLabel(this);
    m_statsLabel = new QLabel(this);
    m_hoverLabel = new QLabel(this);
    statusBar()->addWidget(m_frameLabel);
    statusBar()->addWidget(m_statsLabel);
    statusBar()->addPermanentWidget(m_hoverLabel);

    buildActions();
    for (ImageView* v : {m_leftView, m_rightView, m_disparityView, m_obstacleView}) connect(v, &ImageView::hovered, this, &MainWindow::showHover);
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

void MainWindow::showFramePaused(qint64 index) {
    m_playAction->setChecked(false);
    m_engine.seek(index);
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
    m_leftView->setImage(withObstacles(toQImage(r->rectifiedLeft), *r));
    m_rightView->setImage(toQImage(r->rectifiedRight));
    m_disparityView->setImage(toQImage(stereo::colorizeDisparity(r->disparity)));
    m_obstacleView->setImage(withObstacles(labelImage(*r), *r));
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
    m_statsLabel->setText(QString("%1: %2 ms  |  %3 frames/s shown  |  %4 m/s, look-ahead %5 m, %6 obstacle(s)")
                              .arg(QString::fromStdString(r->matcherName))
                              .arg(r->totalMs, 0, 'f', 1)
                              .arg(m_fpsEstimate, 0, 'f', 1)
                              .arg(r->speedMps, 0, 'f', 1)
                              .arg(r->lookaheadM, 0, 'f', 2)
                              .arg(r->obstacles.size()));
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
