#include "main_window/main_window.hpp"

#include <QApplication>
#include <QComboBox>
#include <QDateTime>
#include <QDesktopServices>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QGuiApplication>
#include <QInputDialog>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QScreen>
#include <QScrollArea>
#include <QSettings>
#include <QSlider>
#include <QStatusBar>
#include <QStyle>
#include <QTabBar>
#include <QTextBrowser>
#include <QTimer>
#include <QToolBar>
#include <QUrl>
#include <QVBoxLayout>
#include <cmath>

#include "calib/self_mask_editor.hpp"
#include "capture/source_uri.hpp"
#include "config/config_io.hpp"
#include "deploy/bundle.hpp"
#include "ground/ground.hpp"
#include "params/parameter_panel.hpp"
#include "sources/open_source_dialog.hpp"
#include "tune/tune_panel.hpp"
#include "stereo/disparity_colormap.hpp"
#include "main_window/message_log.hpp"
#include "views2d/compare_view.hpp"
#include "views2d/image_view.hpp"
#include "views2d/mat_qimage.hpp"
#include "views2d/performance_view.hpp"
#include "views2d/flight_link_view.hpp"
#include "views2d/stage_images.hpp"
#include "views2d/timeline.hpp"
#include "views2d/top_down_view.hpp"
#include "views3d/scene_view.hpp"

namespace parallax::ui {

/// One undoable parameter change: the whole config before and after (configs are small, and a change of
/// one key can coerce others, so whole snapshots are the simple exact form).
class ConfigChangeCommand : public QUndoCommand {
public:
    ConfigChangeCommand(MainWindow& window, config::PipelineConfig before, config::PipelineConfig after, const QString& what)
        : QUndoCommand(what), m_window(window), m_before(std::move(before)), m_after(std::move(after)) {}
    void redo() override {
        // QUndoStack::push() calls redo() at once, but the change is already in force (it was applied to see
        // whether the engine accepts it): skip that first call instead of building the matchers again.
        if (m_alreadyApplied) {
            m_alreadyApplied = false;
            return;
        }
        m_window.applyQuietly(m_after);
    }
    void undo() override { m_window.applyQuietly(m_before); }
    const config::PipelineConfig& before() const { return m_before; }

private:
    MainWindow& m_window;
    config::PipelineConfig m_before, m_after;
    bool m_alreadyApplied = true;
};

namespace {
/// Help > Documentation: the files shipped in the package's doc folder (and the source tree's docs/).
const std::pair<const char*, const char*> kDocumentation[] = {
    {"../README.md", "README: quick start and opening the public datasets"},
    {"tuning.md", "Tuning: presets, the Tune dock, sweeps"},
    {"parameters.md", "Every parameter"},
    {"quality.md", "Quality: accuracy on real and synthetic scenes"},
    {"benchmarks.md", "Benchmarks"},
    {"drone.md", "The drone: bundles, fly, MAVLink"},
    {"architecture.md", "Architecture"},
};
}  // namespace

MainWindow::MainWindow(EngineBridge& engine, QWidget* parent) : QMainWindow(parent), m_engine(engine) {
    setWindowTitle("Parallax");
    setAcceptDrops(true);
    setDockNestingEnabled(true);
    buildViews();

    m_frameLabel = new QLabel(this);
    m_statsLabel = new ElidedLabel(this);
    m_hoverLabel = new QLabel(this);
    m_recLabel = new QLabel(this);
    m_recLabel->setStyleSheet("color: #e33; font-weight: bold");
    m_calibrationLabel = new QLabel(this);
    m_calibrationLabel->setStyleSheet("background: #fc3; color: #000; padding: 1px 6px; font-weight: bold");
    m_calibrationLabel->hide();
    statusBar()->addPermanentWidget(m_calibrationLabel);
    statusBar()->addWidget(m_recLabel);
    statusBar()->addWidget(m_frameLabel);
    statusBar()->addWidget(m_statsLabel, 1);  // takes what is left, and gives way first
    statusBar()->addPermanentWidget(m_hoverLabel);

    buildActions();
    for (ImageView* v : {m_leftView, m_rightView, m_disparityView, m_thresholdView, m_obstacleView, m_classView})
        connect(v, &ImageView::hovered, this, &MainWindow::showHover);
    connect(&m_engine, &EngineBridge::resultReady, this, &MainWindow::showResult);
    connect(&m_engine, &EngineBridge::engineError, this, &MainWindow::showError);
    connect(&m_engine, &EngineBridge::playingChanged, this, [this](bool playing) { m_playAction->setChecked(playing); });
    m_panel->setConfig(m_engine.config());
    m_panel->setReference(m_loaded);
    // Fits the screen: the whole of a small one (1280x720: the docks get all there is), 90 % of a large one.
    const QRect screen = QGuiApplication::primaryScreen() ? QGuiApplication::primaryScreen()->availableGeometry() : QRect(0, 0, 1500, 900);
    resize(screen.width() < 1600 || screen.height() < 1000 ? screen.size() : screen.size() * 0.9);
    m_defaultLayout = saveState(kLayoutVersion);  // what View > Reset layout returns to
    m_leftView->setFocus();  // not the parameter filter: the arrows, Home and End step the clip from the start
}

void MainWindow::saveLayout(QSettings& settings) const {
    settings.setValue("window/geometry", saveGeometry());
    settings.setValue("window/state", saveState(kLayoutVersion));
}

bool MainWindow::restoreLayout(const QSettings& settings) {
    const QByteArray geometry = settings.value("window/geometry").toByteArray(), state = settings.value("window/state").toByteArray();
    if (state.isEmpty()) return false;
    if (!geometry.isEmpty()) restoreGeometry(geometry);
    m_layoutRestored = restoreState(state, kLayoutVersion);  // a layout of another version is ignored: the default stays
    keepTabTitlesWhole();  // restoring makes new tab bars
    return m_layoutRestored;
}

void MainWindow::sizeDocksToWindow() {
    // Without a central widget Qt shares the width between the two dock areas by their hints, which gave the
    // parameter panel half of a 4K screen and the left view half of what the right one got: the parameter column
    // is wide enough for label, slider, number and reset, the views share the rest equally.
    auto* params = findChild<QDockWidget*>("panel.parameters");
    auto* left = findChild<QDockWidget*>("view.left");
    auto* right = findChild<QDockWidget*>("view.right");
    if (!params || !left || !right) return;
    const int panel = std::clamp(width() / 4, 360, 560);
    const int view = std::max(200, (width() - panel) / 2);
    resizeDocks({params, left, right}, {panel, view, view}, Qt::Horizontal);
}

void MainWindow::showEvent(QShowEvent* e) {
    QMainWindow::showEvent(e);
    if (m_docksSized) return;
    m_docksSized = true;
    if (m_layoutRestored) return;  // the user's own layout stays as it was saved
    sizeDocksToWindow();
}

void MainWindow::resetLayout() {
    restoreState(m_defaultLayout, kLayoutVersion);
    sizeDocksToWindow();
    keepTabTitlesWhole();  // restoring makes new tab bars
    for (QDockWidget* d : findChildren<QDockWidget*>())
        if (d->objectName() == "view.left" || d->objectName() == "view.right" || d->objectName() == "view.disparity" ||
            d->objectName() == "view.obstacles" || d->objectName() == "panel.parameters")
            d->raise();
    statusBar()->showMessage("layout reset", 5000);
}

MainWindow::~MainWindow() {
    m_closing = true;
    // Closing hides the docks after this object is gone; the Self mask dock's hide must not redraw into it.
    if (m_maskDock) m_maskDock->disconnect(this);
    m_export.waitForFinished();
}

void MainWindow::buildViews() {
    // Views are docks, tabbed in four areas; any can be torn off, re-docked or closed (View menu brings it back).
    m_leftView = new ImageView("Left (rectified): spheres, sensor cones, blocked grids (bottom, m)", this);
    m_rightView = new ImageView("Right (rectified)", this);
    m_disparityView = new ImageView("Disparity (filtered)", this);
    m_thresholdView = new ImageView("Threshold: nearer than the look-ahead distance", this);
    m_obstacleView = new ImageView("Obstacles (connected components)", this);
    m_classView = new ImageView("Classes: road green, obstacle red, above the flight level violet (dashed: its horizon)", this);
    m_vDisparityView = new ImageView("V-disparity and road profile", this);
    m_uDisparityView = new ImageView("U-disparity: columns x disparity, look-ahead line", this);
    m_topDown = new TopDownView(this);
    m_performance = new PerformanceView(this);
    m_flightLink = new FlightLinkView(this);
    m_scene = new SceneView(this);
    // Docks whose content is a form or a table (flight link, compare, tune) scroll inside a small dock instead of
    // making the window wider than a 1024x700 screen (their forms need 350-1100 px).
    auto dock = [this](QWidget* w, const QString& title, const QString& name, bool scrollable = false) {
        auto* d = new QDockWidget(title, this);
        d->setObjectName(name);
        if (scrollable) {
            auto* scroll = new QScrollArea(d);
            scroll->setWidgetResizable(true);
            scroll->setFrameShape(QFrame::NoFrame);
            scroll->setWidget(w);
            d->setWidget(scroll);
        } else {
            d->setWidget(w);
        }
        return d;
    };
    QDockWidget* left = dock(m_leftView, "Left", "view.left");
    QDockWidget* right = dock(m_rightView, "Right", "view.right");
    QDockWidget* disparity = dock(m_disparityView, "Disparity", "view.disparity");
    QDockWidget* threshold = dock(m_thresholdView, "Threshold", "view.threshold");
    QDockWidget* obstacles = dock(m_obstacleView, "Obstacles", "view.obstacles");
    QDockWidget* classes = dock(m_classView, "Classes", "view.classes");
    QDockWidget* vdisp = dock(m_vDisparityView, "V-disparity", "view.vdisparity");
    QDockWidget* udisp = dock(m_uDisparityView, "U-disparity", "view.udisparity");
    QDockWidget* topDown = dock(m_topDown, "Top-down / sectors", "view.topdown");
    QDockWidget* perf = dock(m_performance, "Performance", "view.performance");
    QDockWidget* flightLink = dock(m_flightLink, "Flight link", "view.flightlink", true);
    QDockWidget* scene = dock(m_scene, "3D", "view.3d");
    m_panel = new ParameterPanel(this);
    QDockWidget* params = dock(m_panel, "Parameters", "panel.parameters");
    addDockWidget(Qt::LeftDockWidgetArea, left);
    splitDockWidget(left, right, Qt::Horizontal);
    splitDockWidget(left, disparity, Qt::Vertical);
    splitDockWidget(right, obstacles, Qt::Vertical);
    tabifyDockWidget(left, classes);
    tabifyDockWidget(right, threshold);
    tabifyDockWidget(disparity, vdisp);
    tabifyDockWidget(disparity, udisp);
    tabifyDockWidget(obstacles, topDown);
    tabifyDockWidget(obstacles, perf);
    tabifyDockWidget(obstacles, flightLink);
    tabifyDockWidget(obstacles, scene);
    for (QDockWidget* d : {left, right, disparity, obstacles}) d->raise();
    addDockWidget(Qt::RightDockWidgetArea, params);
    m_tune = new TunePanel(m_engine, [this](const config::PipelineConfig& c, const QString& what) { return applyChange(c, what); }, this);
    QDockWidget* tuneDock = dock(m_tune, "Tune", "panel.tune", true);
    addDockWidget(Qt::RightDockWidgetArea, tuneDock);
    tabifyDockWidget(params, tuneDock);
    params->raise();
    m_compare = new CompareView(m_engine, [this]() -> qint64 { return m_current ? m_current->index : -1; }, this);
    m_compare->setSources([this] { return m_tune->bestConfig(); }, [this] { return configBeforeLastChange(); });
    QDockWidget* compare = dock(m_compare, "A/B compare", "view.compare", true);
    tabifyDockWidget(obstacles, compare);
    m_messages = new MessageLog(this);
    QDockWidget* messages = dock(m_messages, "Messages", "view.messages");
    tabifyDockWidget(obstacles, messages);
    connect(m_messages, &MessageLog::countChanged, messages, [messages](int n) {
        messages->setWindowTitle(n > 0 ? QString("Messages (%1)").arg(n) : QString("Messages"));
    });
    obstacles->raise();
    m_maskEditor = new SelfMaskEditor(this);
    m_maskDock = dock(m_maskEditor, "Self mask", "panel.selfmask", true);
    addDockWidget(Qt::RightDockWidgetArea, m_maskDock);
    tabifyDockWidget(params, m_maskDock);
    m_maskDock->hide();  // Edit > Draw self mask shows it; clicks on the views draw only while it is shown
    params->raise();
    connect(m_maskEditor, &SelfMaskEditor::changed, this, [this] { drawViews(); });
    connect(m_maskEditor, &SelfMaskEditor::saved, this, [this](const QString& path) { applySelfMaskFile(path); });
    connect(m_maskDock, &QDockWidget::visibilityChanged, this, [this] { drawViews(); });  // the drawing shown or not (disconnected in ~MainWindow)
    for (auto [v, view] : cameraViews()) {
        connect(v, &ImageView::pressed, this, [this, view = view](QPointF p, Qt::MouseButton button) {
            if (drawingSelfMask() && button == Qt::LeftButton) m_maskEditor->addPoint(view, p);
        });
        // A double click ends the polygon at its point: the press before it (from a real mouse) added that point
        // already, else it is added now.
        connect(v, &ImageView::doubleClicked, this, [this, v = v, view = view](QPointF p) {
            if (!drawingSelfMask()) return;
            // Within a few screen pixels of the last point is the same point (a hand moves a little between clicks).
            const QPolygonF& open = m_maskEditor->openPolygon(view);
            if (open.isEmpty() || QLineF(open.back(), p).length() > 4 * v->imagePixelsPerWidgetPixel()) m_maskEditor->addPoint(view, p);
            m_maskEditor->closePolygon(view);
        });
        connect(v, &ImageView::keyPressed, this, [this, view = view](int key) {
            if (drawingSelfMask()) m_maskEditor->handleKey(view, key);
        });
    }
    setCentralWidget(nullptr);
    connect(m_panel, &ParameterPanel::changeRequested, this, &MainWindow::onPanelChange);
    keepTabTitlesWhole();
    for (QDockWidget* d : findChildren<QDockWidget*>()) {
        // A dock moved into other tabs gets a new tab bar: keep its titles whole too.
        connect(d, &QDockWidget::dockLocationChanged, this, [this] { QTimer::singleShot(0, this, [this] { keepTabTitlesWhole(); }); });
        connect(d, &QDockWidget::topLevelChanged, this, [this] { QTimer::singleShot(0, this, [this] { keepTabTitlesWhole(); }); });
    }
    for (QDockWidget* d : findChildren<QDockWidget*>())
        connect(d, &QDockWidget::visibilityChanged, this, [this](bool visible) {
            if (visible) QTimer::singleShot(0, this, [this] { drawViews(); });  // after the tab switch took effect
        });
}

void MainWindow::keepTabTitlesWhole() {
    // Qt elides dock tab titles to "Di..." when the area is narrow; whole titles with scroll arrows read better.
    for (QTabBar* bar : findChildren<QTabBar*>(QString(), Qt::FindDirectChildrenOnly)) {
        bar->setElideMode(Qt::ElideNone);
        bar->setUsesScrollButtons(true);
    }
}

void MainWindow::buildActions() {
    QMenu* file = menuBar()->addMenu("&File");
    file->addAction("Open &source...", this, [this] {
        OpenSourceDialog dialog(QString::fromStdString(m_engine.sourceUri()), this);
        if (dialog.exec() == QDialog::Accepted && !dialog.uri().isEmpty()) openSource(dialog.uri());
    }, QKeySequence::Open);
    m_recentMenu = file->addMenu("Open &recent");
    connect(m_recentMenu, &QMenu::aboutToShow, this, [this] {
        m_recentMenu->clear();
        for (const QString& uri : RecentSources::list()) m_recentMenu->addAction(uri, this, [this, uri] { openSource(uri); });
        if (m_recentMenu->isEmpty()) m_recentMenu->addAction("(none yet)")->setEnabled(false);
    });
    file->addAction("Load &config...", this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, "Load config", {}, "YAML config (*.yaml *.yml)");
        if (!path.isEmpty()) loadConfig(path);
    });
    file->addAction("&Save config...", this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, "Save config", "parallax.yaml", "YAML config (*.yaml)");
        if (path.isEmpty()) return;
        if (Status s = config::saveConfigFile(m_engine.config(), path.toStdString()); !s) {
            showError("save config: " + QString::fromStdString(s.message()));
            QMessageBox::warning(this, "Save config", QString::fromStdString(s.message()));
        }
        else statusBar()->showMessage("config saved to " + path, 8000);
    }, QKeySequence::Save);
    file->addAction("&Export drone bundle...", this, [this] {
        const QString dir = QFileDialog::getSaveFileName(this, "Export drone bundle (a folder)", "drone-bundle");
        if (!dir.isEmpty()) exportBundle(dir);
    });
    file->addAction("&Import drone bundle (compare)...", this, &MainWindow::chooseBundleImport);
    file->addAction("Open &MAVLink recording (.tlog)...", this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, "Open MAVLink recording", {}, "MAVLink telemetry logs (*.tlog);;All files (*)");
        if (!path.isEmpty()) openMavlinkRecording(path);
    });
    file->addSeparator();
    m_recordAction = file->addAction("&Record raw stream...");
    m_recordAction->setCheckable(true);
    m_recordAction->setShortcut(QKeySequence("Ctrl+R"));
    m_recordAction->setToolTip("Record the source's raw frames, times, sensor inputs and config into a clip folder");
    connect(m_recordAction, &QAction::toggled, this, &MainWindow::chooseRecording);
    file->addAction("Export &processed frames...", this, &MainWindow::chooseFrameExport);
    QMenu* snapshots = file->addMenu("Save s&napshot of");
    connect(snapshots, &QMenu::aboutToShow, this, [this, snapshots] {
        snapshots->clear();
        for (QDockWidget* d : findChildren<QDockWidget*>())
            snapshots->addAction(d->windowTitle(), this, [this, name = d->objectName(), title = d->windowTitle()] {
                const QString path = QFileDialog::getSaveFileName(this, "Save snapshot", title.toLower().replace(' ', '-') + ".png", "PNG (*.png)");
                if (!path.isEmpty()) saveSnapshot(name, path);
            });
    });
    file->addAction("Save point &cloud...", this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, "Save point cloud", "frame.pcd", "Point clouds (*.pcd *.ply)");
        if (!path.isEmpty()) saveCloud(path);
    });
    file->addSeparator();
    file->addAction("&Quit", this, &QWidget::close, QKeySequence::Quit);

    QMenu* edit = menuBar()->addMenu("&Edit");
    QAction* undo = m_undo.createUndoAction(this, "&Undo");
    undo->setShortcut(QKeySequence::Undo);
    QAction* redo = m_undo.createRedoAction(this, "&Redo");
    redo->setShortcut(QKeySequence::Redo);
    edit->addAction(undo);
    edit->addAction(redo);
    edit->addSeparator();
    edit->addAction("Draw &self mask...", this, [this] { startDrawingSelfMask(); })
        ->setToolTip("Draw the vehicle's own parts on the left and right views and save them as a mask file");
    edit->addSeparator();
    edit->addAction("&Changes since loaded config...", this, [this] {
        const QStringList changes = changesSinceLoaded();
        QMessageBox::information(this, "Changes since the loaded config",
                                 changes.isEmpty() ? QString("No changes.") : changes.join("\n"));
    });
    edit->addAction("Reset &all to defaults", this, [this] {
        const auto changed = config::Registry::instance().differences(m_engine.config(), config::PipelineConfig{}).size();
        if (applyChange(config::PipelineConfig{}, "reset all to defaults"))
            statusBar()->showMessage(QString("reset %1 key(s) to their defaults (Edit > Undo brings them back)").arg(changed), 8000);
    });

    QMenu* presets = menuBar()->addMenu("&Presets");
    presets->setToolTipsVisible(true);
    connect(presets, &QMenu::aboutToShow, this, [this, presets] {
        presets->clear();
        for (const Preset& p : m_presets.list()) {
            QAction* a = presets->addAction(p.shipped ? p.name : p.name + "  (yours)", this, [this, name = p.name] { applyPreset(name); });
            a->setToolTip(p.description.isEmpty() ? p.path : p.description);
            a->setStatusTip(a->toolTip());
        }
        presets->addSeparator();
        presets->addAction("&Save current as preset...", this, [this] {
            bool ok = false;
            const QString name = QInputDialog::getText(this, "Save as preset", "Preset name:", QLineEdit::Normal, {}, &ok).trimmed();
            if (!ok || name.isEmpty()) return;
            const bool exists = m_presets.userPresetExists(name);
            if (exists && QMessageBox::question(this, "Save as preset", "Replace your preset '" + name + "'?") != QMessageBox::Yes) return;
            savePreset(name, exists);
        });
        presets->addAction("Open the presets &folder", this, [this] {
            QDir().mkpath(m_presets.userDir());
            openDocument(QUrl::fromLocalFile(m_presets.userDir()));
        });
    });

    QMenu* view = menuBar()->addMenu("&View");
    for (QDockWidget* d : findChildren<QDockWidget*>()) {
        view->addAction(d->toggleViewAction());
        // A view brought back from the menu comes to the front of its tabs, not hidden behind another.
        connect(d->toggleViewAction(), &QAction::triggered, d, [d](bool shown) {
            if (shown) QTimer::singleShot(0, d, [d] { d->raise(); });  // once its tab is back (the next layout pass)
        });
    }
    view->addSeparator();
    view->addAction("Reset &layout", this, &MainWindow::resetLayout);
    view->addSeparator();
    m_epipolarAction = view->addAction("&Epipolar lines on left and right");
    m_epipolarAction->setCheckable(true);
    m_epipolarAction->setShortcut(QKeySequence("Ctrl+E"));
    m_epipolarAction->setToolTip("Rows in both rectified views: a point must lie on the same row in each");
    connect(m_epipolarAction, &QAction::toggled, this, [this] { drawViews(); });
    m_selfMaskAction = view->addAction("&Self mask on left and right");
    m_selfMaskAction->setCheckable(true);
    m_selfMaskAction->setChecked(true);
    m_selfMaskAction->setToolTip("Hatch the vehicle's own parts (--self-mask, ?self_mask=): their disparities are dropped");
    connect(m_selfMaskAction, &QAction::toggled, this, [this] { drawViews(); });

    QToolBar* bar = addToolBar("Playback");
    bar->setObjectName("playback");
    m_playAction = bar->addAction("Pause");
    m_playAction->setCheckable(true);
    m_playAction->setChecked(true);
    m_playAction->setShortcut(Qt::Key_Space);
    m_playAction->setToolTip("Play or pause (Space)");
    connect(m_playAction, &QAction::toggled, this, [this](bool playing) {
        m_playAction->setText(playing ? "Pause" : "Play");
        m_engine.setPlaying(playing);
    });
    QAction* first = bar->addAction("First");
    first->setShortcut(Qt::Key_Home);
    first->setToolTip("The clip's first frame (Home)");
    connect(first, &QAction::triggered, this, [this] {
        if (seekableFrameCount() > 0) showFramePaused(0);
    });
    QAction* back = bar->addAction("Back");
    back->setShortcuts({QKeySequence(Qt::Key_Comma), QKeySequence(Qt::Key_Left)});
    back->setToolTip("Pause and show the previous frame (, or Left)");
    connect(back, &QAction::triggered, this, [this] {
        if (m_current && m_current->index > 0) showFramePaused(m_current->index - 1);
    });
    QAction* step = bar->addAction("Step");
    step->setShortcuts({QKeySequence(Qt::Key_Period), QKeySequence(Qt::Key_Right)});
    step->setToolTip("Pause and show the next frame (. or Right)");
    connect(step, &QAction::triggered, this, [this] {
        m_playAction->setChecked(false);
        m_engine.step();
    });
    QAction* last = bar->addAction("Last");
    last->setShortcut(Qt::Key_End);
    last->setToolTip("The clip's last frame (End)");
    connect(last, &QAction::triggered, this, [this] {
        if (const qint64 n = seekableFrameCount(); n > 0) showFramePaused(n - 1);
    });
    // PgUp / PgDn: ten frames back or ahead, paused (review a clip faster than frame by frame).
    QAction* back10 = new QAction("Back 10 frames", this);
    back10->setShortcut(Qt::Key_PageUp);
    connect(back10, &QAction::triggered, this, [this] {
        if (m_current && seekableFrameCount() > 0) showFramePaused(std::max<qint64>(0, m_current->index - 10));
    });
    QAction* ahead10 = new QAction("Ahead 10 frames", this);
    ahead10->setShortcut(Qt::Key_PageDown);
    connect(ahead10, &QAction::triggered, this, [this] {
        if (const qint64 n = seekableFrameCount(); m_current && n > 0) showFramePaused(std::min<qint64>(n - 1, m_current->index + 10));
    });
    addActions({back10, ahead10});
    QAction* loop = bar->addAction("Loop");
    loop->setCheckable(true);
    loop->setChecked(true);
    loop->setToolTip("Start the clip again when it ends");
    connect(loop, &QAction::toggled, this, [this](bool on) {
        m_engine.setLoop(on);
    });
    auto* speed = new QComboBox(this);
    for (const char* s : {"0.25x", "0.5x", "1x", "2x", "4x", "max"}) speed->addItem(s);
    speed->setCurrentText("1x");
    speed->setToolTip("Playback speed relative to the clip's frame rate (max: as fast as processing allows)");
    bar->addWidget(speed);
    connect(speed, &QComboBox::currentTextChanged, this, [this](const QString& t) {
        m_engine.setSpeed(t == "max" ? 0.0 : t.chopped(1).toDouble());
    });
    // The seek slider with the clip review's timeline of events and bookmarks right under it, the two over one span:
    // a frame's mark lies under the slider's handle when the slider shows that frame.
    auto* seekArea = new QWidget(this);
    auto* seekLayout = new QVBoxLayout(seekArea);
    seekLayout->setContentsMargins(0, 0, 0, 0);
    seekLayout->setSpacing(0);
    m_frameSlider = new QSlider(Qt::Horizontal, seekArea);
    m_frameSlider->setMinimumWidth(120);
    seekLayout->addWidget(m_frameSlider);
    // A drag, a click on the track and a key on the slider all move the frame (the frame shown sets the value with
    // signals blocked, so only a person's change seeks).
    connect(m_frameSlider, &QSlider::valueChanged, this, [this](int v) { m_engine.seek(v); });
    m_timeline = new Timeline(seekArea);
    m_timeline->setEndMargin(m_frameSlider->style()->pixelMetric(QStyle::PM_SliderLength, nullptr, m_frameSlider) / 2);
    seekLayout->addWidget(m_timeline);
    seekArea->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    bar->addWidget(seekArea);
    connect(m_timeline, &Timeline::seekRequested, this, [this](qint64 f) { showFramePaused(f); });
    QMenu* nav = menuBar()->addMenu("&Review");
    nav->addAction("Toggle &bookmark", this, [this] {
        if (m_current) m_timeline->toggleBookmark(m_current->index);
    }, QKeySequence("Ctrl+B"));
    nav->addAction("&Next event or bookmark", this, [this] {
        if (const qint64 f = m_timeline->nextMark(+1); f >= 0) showFramePaused(f);
    }, QKeySequence("Ctrl+Right"));
    nav->addAction("&Previous event or bookmark", this, [this] {
        if (const qint64 f = m_timeline->nextMark(-1); f >= 0) showFramePaused(f);
    }, QKeySequence("Ctrl+Left"));

    QMenu* help = menuBar()->addMenu("&Help");
    help->addAction("&Keyboard shortcuts", this, [this] {
        QMessageBox box(QMessageBox::NoIcon, "Keyboard shortcuts", "<table>" + shortcutList().join("") + "</table>", QMessageBox::Ok, this);
        box.setTextFormat(Qt::RichText);
        box.exec();
    }, QKeySequence::HelpContents);
    help->addAction("&First steps", this, &MainWindow::showFirstSteps);
    QMenu* docs = help->addMenu("&Documentation");
    connect(docs, &QMenu::aboutToShow, this, [this, docs] {
        docs->clear();
        const QString dir = documentationDir();
        if (dir.isEmpty()) {
            docs->addAction("(not installed: see README.md and docs/ beside the source)")->setEnabled(false);
            return;
        }
        for (const auto& [docFile, title] : kDocumentation)
            if (QFileInfo::exists(dir + "/" + docFile))
                docs->addAction(title, this, [this, path = dir + "/" + docFile] { openDocument(QUrl::fromLocalFile(path)); });
    });
    help->addAction("&About Parallax", this, [this] {
        QMessageBox::about(this, "About Parallax",
                           QString("<b>Parallax %1</b><p>Stereo-vision obstacle detection for drones: tune it here, run it with "
                                   "<tt>parallax-cli run</tt>, fly it with <tt>parallax-cli fly</tt>.</p>"
                                   "<p>Documentation: README.md and docs/ beside the source, <tt>man parallax-cli</tt> where installed.</p>")
                               .arg(QApplication::applicationVersion()));
    });
}

QString MainWindow::documentationDir() {
    // Installed: PREFIX/share/doc/parallax/docs beside PREFIX/bin; a build run from the source tree: its docs/.
    const QString installed = QCoreApplication::applicationDirPath() + "/../share/doc/parallax/docs";
    if (QFileInfo::exists(installed + "/tuning.md")) return QDir(installed).canonicalPath();
#ifdef PARALLAX_SOURCE_DIR
    if (QFileInfo::exists(PARALLAX_SOURCE_DIR "/docs/tuning.md")) return QStringLiteral(PARALLAX_SOURCE_DIR "/docs");
#endif
    return {};
}

void MainWindow::openDocument(const QUrl& url) {
    if (!QDesktopServices::openUrl(url)) showError("cannot open " + url.toDisplayString() + ": no program on this desktop opens it");
}

void MainWindow::showFirstSteps() {
    QDialog dialog(this);
    dialog.setWindowTitle("First steps");
    auto* text = new QTextBrowser(&dialog);
    text->setOpenLinks(false);  // a link opens the document outside; the page itself stays
    connect(text, &QTextBrowser::anchorClicked, this, [this](const QUrl& url) { openDocument(url); });
    text->setHtml(firstStepsHtml(documentationDir()));
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, &dialog);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    auto* layout = new QVBoxLayout(&dialog);
    layout->addWidget(text);
    layout->addWidget(buttons);
    dialog.resize(640, 560);
    dialog.exec();
}

QString MainWindow::firstStepsHtml(const QString& docsDir) {
    auto link = [&](const QString& file, const QString& title) {
        return docsDir.isEmpty() || !QFileInfo::exists(docsDir + "/" + file)
                   ? "<i>" + title + "</i> (docs/" + file + ")"
                   : "<a href=\"" + QUrl::fromLocalFile(docsDir + "/" + file).toString() + "\">" + title + "</a>";
    };
    return "<h3>First steps with Parallax</h3><ol>"
           "<li><b>Open a source</b> (File &gt; Open source, Ctrl+O): <tt>sample:</tt> is the bundled flight; a clip folder, an "
           "image pair, a sequence with its calibration, a camera or a stream work the same. Without a calibration the "
           "yellow label says depths are not metres.</li>"
           "<li><b>Watch the stages</b>: Left (spheres and sensor cones), Disparity (colour legend in px and m), Threshold, "
           "Obstacles, Classes, V- and U-disparity, Top-down (regions, waypoint and the 72 sectors), 3D. Hover a view for "
           "disparity, depth and class under the mouse.</li>"
           "<li><b>Review</b>: Space plays and pauses, Left/Right (or , and .) step, PgUp/PgDn jump 10 frames, Home/End go "
           "to the ends; Ctrl+B bookmarks, Ctrl+Left/Right jump between events and bookmarks.</li>"
           "<li><b>Tune</b>: every slider of the Parameters panel is a registry key (its tooltip says what it does and, when "
           "greyed, why it does nothing now). Ctrl+Z undoes any change; the Presets menu starts from fast, accurate, road "
           "or indoor settings, and saves your own. The Tune dock searches keys over a clip; A/B compare shows two configs.</li>"
           "<li><b>Deploy</b>: File &gt; Save config writes YAML for <tt>parallax-cli run --config</tt>; File &gt; Export drone "
           "bundle writes what <tt>parallax-cli fly --bundle</tt> flies.</li></ol>"
           "<p>More: " + link("../README.md", "README") + ", " + link("tuning.md", "tuning") + ", " + link("parameters.md", "every parameter") +
           ", " + link("quality.md", "quality on real data") + ", " + link("drone.md", "the drone") + ".</p>";
}

QStringList MainWindow::shortcutList() const {
    // From the actions themselves, so the list cannot drift from what the keys do.
    QStringList rows;
    for (const QAction* a : findChildren<QAction*>()) {
        if (a->shortcuts().isEmpty() || a->text().isEmpty()) continue;
        QStringList keys;
        for (const QKeySequence& k : a->shortcuts()) keys << k.toString(QKeySequence::NativeText);
        rows << "<tr><td>" + keys.join(", ").toHtmlEscaped() + "</td><td>&nbsp;&nbsp;" + QString(a->text()).remove('&').toHtmlEscaped() + "</td></tr>";
    }
    for (const auto& k : SelfMaskEditor::kDrawingKeys)
        rows << "<tr><td>" + QString(k.name).toHtmlEscaped() + "</td><td>&nbsp;&nbsp;" + QString("Self mask (on a view, while drawing): %1").arg(k.does).toHtmlEscaped() + "</td></tr>";
    rows.sort();
    return rows;
}

qint64 MainWindow::seekableFrameCount() const {
    const pipeline::Runner* r = m_engine.runner();
    return r && r->sourceInfo().seekable ? r->sourceInfo().frameCount : 0;
}

void MainWindow::updateSourceControls() {
    const pipeline::Runner* r = m_engine.runner();
    const bool seekable = r && r->sourceInfo().seekable && r->sourceInfo().frameCount > 0;
    m_frameSlider->setEnabled(seekable);
    const QSignalBlocker block(m_frameSlider);  // a range change is not a seek
    if (seekable) m_frameSlider->setRange(0, static_cast<int>(r->sourceInfo().frameCount - 1));
    m_timeline->setFrameCount(seekable ? r->sourceInfo().frameCount : 0);
}

bool MainWindow::openSource(const QString& uriIn, const QString& calibration, const QString& selfMask) {
    // A calibration or self mask given beside the URI goes into it, so that what reopens it (Open recent, the Open
    // source dialog, Export processed frames) opens the same.
    // Absolute, so that a recent source reopens from any folder (a EuRoC pair is two files).
    auto absolute = [](const QString& paths) {
        QStringList out;
        for (const QString& p : paths.split(',')) out << QFileInfo(p).absoluteFilePath();
        return out.join(',').toStdString();
    };
    std::string composed = uriIn.toStdString();
    if (!calibration.isEmpty()) composed = capture::withOption(composed, "calibration", absolute(calibration));
    if (!selfMask.isEmpty()) composed = capture::withOption(composed, "self_mask", absolute(selfMask));
    const QString uri = QString::fromStdString(composed);
    if (m_recordAction->isChecked()) {
        stopRecording();  // a recording belongs to one source
        const QSignalBlocker block(m_recordAction);
        m_recordAction->setChecked(false);
    }
    if (Status s = m_engine.open(composed); !s) {
        showError(QString::fromStdString(s.message()));
        if (!m_engine.runner()) {  // nothing plays: the button must not say Pause (a source that was open keeps playing)
            const QSignalBlocker block(m_playAction);
            m_playAction->setChecked(false);
        }
        return false;
    }
    const bool nominal = m_engine.runner() && m_engine.runner()->calibrationIsNominal();
    m_calibrationLabel->setText(nominal ? "Nominal calibration: depths are not metres (give ?calibration=FILE or --calibration FILE)" : QString());
    m_calibrationLabel->setVisible(nominal);
    if (nominal)
        m_messages->add(MessageLog::Severity::Warning, uri + ": no calibration found; a nominal rectified camera is assumed, so depths, "
                                                           "spheres and sectors are not in metres (give ?calibration=FILE or --calibration FILE)");
    if (m_engine.runner()) {
        // The vehicle's own parts in view: say what is dropped, so an unmatched patch is not taken for a fault.
        const calib::StereoCalibration& c = m_engine.runner()->calibration();
        if (!c.selfMask.empty())
            m_messages->add(MessageLog::Severity::Info, uri + ": " + QString::fromStdString(calib::describeSelfMask(c.selfMask, c.imageSize)) +
                                                            ": in force, disparities that see the vehicle are dropped");
        for (const auto& w : c.warnings()) m_messages->add(MessageLog::Severity::Warning, QString::fromStdString(w) + " (export refuses it)");
    }
    // A drawing in progress belongs to the cameras it was drawn on: another clip of the same rig keeps it, other
    // cameras start from their own mask (said when the drawing was not saved).
    if (m_maskDock->isVisible() && m_engine.runner() && !m_maskEditor->drawsFor(m_engine.runner()->calibration())) {
        if (m_maskEditor->unsaved())
            m_messages->add(MessageLog::Severity::Warning, "the self mask drawn for the previous cameras was not saved; " + uri +
                                                               " has other cameras, so the drawing starts over from its mask");
        restartMaskDrawing();
    }
    setWindowTitle("Parallax - " + uri + (nominal ? " (nominal calibration)" : ""));
    RecentSources::add(uri);
    updateSourceControls();
    return true;
}

std::array<std::pair<ImageView*, calib::CameraView>, 2> MainWindow::cameraViews() const {
    return {{{m_leftView, calib::CameraView::Left}, {m_rightView, calib::CameraView::Right}}};
}

bool MainWindow::drawingSelfMask() const {
    const pipeline::Runner* runner = m_engine.runner();
    return m_maskDock && m_maskDock->isVisible() && runner && m_maskEditor->drawsFor(runner->calibration());
}

bool MainWindow::startDrawingSelfMask() {
    const pipeline::Runner* runner = m_engine.runner();
    if (!runner) {
        showError("Draw self mask: open a source first");
        return false;
    }
    // The same cameras go on with the drawing (hiding the panel loses nothing); others start from their own mask.
    if (!m_maskEditor->drawsFor(runner->calibration()) && !restartMaskDrawing()) return false;
    m_maskDock->show();
    m_maskDock->raise();
    raiseView("left");
    raiseView("right");
    statusBar()->showMessage("Self mask: click on the left or right view to add points, double-click to close a polygon", 8000);
    drawViews();
    return true;
}

bool MainWindow::restartMaskDrawing() {
    const pipeline::Runner* runner = m_engine.runner();
    if (!runner) return false;
    if (Status s = m_maskEditor->setSource(runner->calibration(), m_engine.config().rectify); !s) {
        showError("Draw self mask: " + QString::fromStdString(s.message()));
        return false;
    }
    return true;
}

bool MainWindow::applySelfMaskFile(const QString& path) {
    const std::string uri = capture::withOption(m_engine.sourceUri(), "self_mask", path.toStdString());
    const qint64 frame = m_current ? m_current->index : -1;
    const bool paused = !m_playAction->isChecked();
    if (!openSource(QString::fromStdString(uri))) return false;
    if (paused && frame >= 0 && frame < seekableFrameCount()) m_engine.seek(frame);  // keep reviewing the same frame
    m_maskEditor->markSaved(path);  // the same cameras: the drawing, an open polygon too, goes on
    statusBar()->showMessage("self mask saved to " + path + " and in force", 8000);
    return true;
}

bool MainWindow::raiseView(const QString& name) {
    for (QDockWidget* d : findChildren<QDockWidget*>())
        if (d->objectName() == name || d->objectName() == "view." + name) {
            d->show();
            d->raise();
            return true;
        }
    QStringList names;
    for (QDockWidget* d : findChildren<QDockWidget*>()) {
        const QString n = d->objectName();
        names << (n.startsWith("view.") ? n.mid(5) : n);  // what raiseView takes: a view's short name, a panel's whole
    }
    names.sort();
    showError("no view named " + name + " (views: " + names.join(", ") + ")");
    return false;
}

bool MainWindow::openMavlinkRecording(const QString& path) {
    if (Status s = m_flightLink->openTlog(path); !s) {
        showError(QString::fromStdString(s.message()));
        return false;
    }
    raiseView("view.flightlink");
    statusBar()->showMessage("showing " + path + " in the Flight link view (Back to the pipeline returns)", 8000);
    return true;
}

bool MainWindow::showFramePaused(qint64 index) {
    m_playAction->setChecked(false);
    // Past the clip's end the last frame, and said (a seek past the end read nothing and the first frame stayed).
    const qint64 count = m_engine.runner() ? m_engine.runner()->sourceInfo().frameCount : -1;
    const qint64 shown = std::max<qint64>(0, count > 0 ? std::min(index, count - 1) : index);
    if (shown != index)  // the range only where the source knows it (below 0 on a live camera: no count)
        showWarning(QString("frame %1 is not in the clip%2: showing frame %3")
                        .arg(index)
                        .arg(count > 0 ? QString(" (frames 0-%1)").arg(count - 1) : QString())
                        .arg(shown));
    m_engine.seek(shown);
    return shown == index;
}

bool MainWindow::loadConfig(const QString& path) {
    const auto loaded = config::loadConfigFile(path.toStdString());
    if (!loaded.config) {
        showError("Config not applied (the previous one stays in force):\n" + QString::fromStdString(loaded.report()));
        return false;
    }
    if (!applyAsReference(*loaded.config, "load " + QFileInfo(path).fileName())) return false;
    statusBar()->showMessage("loaded " + path, 5000);
    return true;
}

bool MainWindow::applyPreset(const QString& name) {
    const auto all = m_presets.list();
    const auto preset = std::find_if(all.begin(), all.end(), [&](const Preset& p) { return p.name == name; });
    if (preset == all.end()) {
        showError("no preset named '" + name + "' (shipped ones and those in " + m_presets.userDir() + ")");
        return false;
    }
    const auto loaded = m_presets.load(*preset);
    if (!loaded.config) {
        showError("Preset '" + name + "' not applied (the config in force stays):\n" + QString::fromStdString(loaded.report()));
        return false;
    }
    if (!applyAsReference(*loaded.config, "preset " + name)) return false;
    const auto keys = config::Registry::instance().differences(config::PipelineConfig{}, m_loaded).size();
    statusBar()->showMessage(QString("preset %1 applied: %2 key(s) differ from the defaults (Edit > Undo returns)").arg(name).arg(keys), 8000);
    return true;
}

bool MainWindow::savePreset(const QString& name, bool replace) {
    if (Status s = m_presets.save(name, m_engine.config(), replace); !s) {
        showError("save preset: " + QString::fromStdString(s.message()));
        return false;
    }
    statusBar()->showMessage("preset " + name + " saved in " + m_presets.userDir() + " (Presets menu)", 8000);
    return true;
}

bool MainWindow::applyAsReference(const config::PipelineConfig& cfg, const QString& what) {
    if (!applyChange(cfg, what)) return false;
    m_loaded = cfg;  // the modified markers now say what differs from this file or preset
    m_panel->setReference(m_loaded);
    return true;
}

bool MainWindow::applyQuietly(const config::PipelineConfig& cfg) {
    const Status s = m_engine.applyConfig(cfg);
    if (!s) showError(QString::fromStdString(s.message()));
    m_panel->setConfig(m_engine.config());  // what is in force, refused or not
    return s.isOk();
}

std::optional<config::PipelineConfig> MainWindow::configBeforeLastChange() const {
    if (m_undo.index() == 0) return std::nullopt;
    const auto* last = dynamic_cast<const ConfigChangeCommand*>(m_undo.command(m_undo.index() - 1));
    if (!last) return std::nullopt;
    return last->before();
}

bool MainWindow::applyChange(const config::PipelineConfig& next, const QString& what) {
    const config::PipelineConfig before = m_dragging ? m_beforeDrag : m_engine.config();
    m_dragging = false;
    if (!applyQuietly(next)) return false;
    if (config::Registry::instance().differences(before, next).empty()) return true;
    m_undo.push(new ConfigChangeCommand(*this, before, next, what));
    return true;
}

void MainWindow::onPanelChange(const config::PipelineConfig& next, const QString& key, bool final) {
    if (!final) {
        // A slider drag: applied live, one undo step when it is released.
        if (!m_dragging) m_beforeDrag = m_engine.config();
        m_dragging = true;
        applyQuietly(next);
        return;
    }
    const auto* e = config::Registry::instance().find(key.toStdString());
    applyChange(next, key + " = " + QString::fromStdString(e ? param::toText(e->get(next)) : std::string()));
}

QStringList MainWindow::changesSinceLoaded() const {
    QStringList out;
    const auto& registry = config::Registry::instance();
    for (const std::string& key : registry.differences(m_loaded, m_engine.config())) {
        const auto* e = registry.find(key);
        out << QString::fromStdString(key + ": " + param::toText(e->get(m_loaded)) + " -> " + param::toText(e->get(m_engine.config())));
    }
    return out;
}

bool MainWindow::exportBundle(const QString& dir) {
    const pipeline::Runner* r = m_engine.runner();
    if (!r) {
        showError("export: open a source first (its calibration goes into the bundle)");
        return false;
    }
    if (r->calibrationIsNominal()) {
        showError("export: the source has no calibration (a nominal f and B are assumed); a drone bundle needs the camera's: "
                  "open the source with ?calibration=FILE or start parallax with --calibration FILE");
        return false;
    }
    if (Status s = deploy::writeBundle(dir.toStdString(), m_engine.config(), r->calibration(), "parallax (GUI)"); !s) {
        showError("export: " + QString::fromStdString(s.message()));
        return false;
    }
    statusBar()->showMessage("drone bundle written to " + dir + " (run it with parallax-cli fly --bundle)", 8000);
    return true;
}

void MainWindow::closeEvent(QCloseEvent* e) {
    if (m_rememberLayout) {
        QSettings settings;
        saveLayout(settings);  // where the docks are comes back next time (parallax restores it at start)
    }
    m_closing = true;  // a running frame export stops at its next frame
    stopRecording();   // a recording is finished (clip.json written), never left half
    QMainWindow::closeEvent(e);
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
    if (e->mimeData()->hasUrls()) e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e) {
    for (const QUrl& url : e->mimeData()->urls()) {
        const QString path = url.toLocalFile();
        if (path.endsWith(".yaml") || path.endsWith(".yml")) loadConfig(path);
        else if (QFileInfo(path).isDir()) openSource("sample:" + path);
    }
}

void MainWindow::drawViews() {
    if (!m_current) return;
    // Only the views a person can see are drawn (a background tab catches up when it is raised): the
    // picture conversions cost milliseconds each, and a slider change should redraw at once.
    const pipeline::FrameResult& r = *m_current;
    const config::PipelineConfig& cfg = m_engine.config();
    const int epipolar = m_epipolarAction->isChecked() ? std::max(8, r.rectifiedLeft.rows / 16) : 0;
    const cv::Mat selfMaskLeft = m_selfMaskAction->isChecked() ? r.selfMaskLeft : cv::Mat();
    const cv::Mat selfMaskRight = m_selfMaskAction->isChecked() ? r.selfMaskRight : cv::Mat();
    if (m_leftView->isVisible()) {
        m_leftView->setImage(withEpipolarLines(
            withSensorCones(withObstacles(withSelfMask(toQImage(r.rectifiedLeft), selfMaskLeft), r), r, cfg), epipolar));
        ImageAnnotations onLeft{gridBand(r, cfg.ground.farthestM), obstacleLabels(r)};
        for (auto& label : sensorConeLabels(r, cfg)) onLeft.labels.push_back(std::move(label));
        m_leftView->setAnnotations(std::move(onLeft));
    }
    if (m_rightView->isVisible()) m_rightView->setImage(withEpipolarLines(withSelfMask(toQImage(r.rectifiedRight), selfMaskRight), epipolar));
    if (drawingSelfMask()) {
        // rectify.* changed since the drawing started: it moves with the views (through raw px).
        if (const auto* runner = m_engine.runner()) {
            const Status s = m_maskEditor->setRectification(runner->calibration(), cfg.rectify);
            const QString error = s ? QString() : QString::fromStdString(s.message());
            if (!error.isEmpty() && error != m_lastMaskError) showError("Self mask: " + error);
            m_lastMaskError = error;
        }
        for (auto [v, view] : cameraViews())
            if (v->isVisible()) {
                v->setImage(withDrawnPolygons(v->image(), m_maskEditor->closedPolygons(view), m_maskEditor->openPolygon(view)));
                v->setAnnotations({});  // the grid band would hide the points along the bottom edge, where a hood is
            }
    }
    if (m_disparityView->isVisible()) {
        m_disparityView->setImage(toQImage(stereo::colorizeDisparity(r.disparity)));
        m_disparityView->setLegend(disparityLegend(r, std::min(m_disparityView->width(), 640), m_disparityView->font()));
    }
    if (m_thresholdView->isVisible()) m_thresholdView->setImage(toQImage(r.obstacleMask));
    if (m_obstacleView->isVisible()) {
        m_obstacleView->setImage(withObstacles(labelImage(r), r));
        m_obstacleView->setAnnotations({{}, obstacleLabels(r)});
    }
    if (m_classView->isVisible()) {
        m_classView->setImage(classImage(r));
        m_classView->setAnnotations({gridBand(r, cfg.ground.farthestM), {}});  // the grids the classes block
    }
    if (m_vDisparityView->isVisible()) m_vDisparityView->setImage(vDisparityImage(r, ground::flattestGroundSlope(cfg.ground, r.baselineM)));
    if (m_uDisparityView->isVisible()) m_uDisparityView->setImage(uDisparityImage(r));
    m_topDown->setResult(m_current, cfg.ground.farthestM);  // cheap: draws in its paint event
    m_scene->setResult(m_current, cfg.ground.farthestM);   // draws only while shown
}

void MainWindow::showResult(const pipeline::FrameResultPtr& r) {
    m_current = r;
    drawViews();
    ++m_framesShown;
    const qint64 now = QDateTime::currentMSecsSinceEpoch();
    if (m_lastShownMs > 0) {
        const double fps = 1000.0 / std::max<qint64>(1, now - m_lastShownMs);
        m_fpsEstimate = m_fpsEstimate > 0 ? 0.9 * m_fpsEstimate + 0.1 * fps : fps;
    }
    m_lastShownMs = now;
    const auto* runner = m_engine.runner();
    m_performance->add(*r, m_fpsEstimate, runner ? runner->droppedResults() : 0);
    m_panel->setRuntimeReason("threshold.manual_speed_mps",
                              r->speedFromTelemetry ? QString("the clip's telemetry gives the speed") : QString());
    // The search stereo.min_range_m made of the disparity count for this camera, in px and metres.
    const int lo = r->rawDisparity.minDisparity, hi = lo + r->rawDisparity.numDisparities - 1;
    m_panel->setRuntimeNote("stereo.num_disparities", r->rawDisparity.numDisparities > 0 && hi > 0 && r->focalPx > 0 && r->baselineM > 0
                                                          ? QString("searching %1-%2 px: %3 m and farther").arg(lo).arg(hi).arg(r->focalPx * r->baselineM / hi, 0, 'f', 2)
                                                          : QString());
    m_flightLink->addResult(*r, m_engine.config());
    const auto count = runner ? runner->sourceInfo().frameCount : -1;
    // Index / last index; a one-frame source (an image pair) says so instead of "frame 0 / 0".
    const QString of = count == 1 ? QString(" of 1") : count > 0 ? QString(" / %1").arg(count - 1) : QString();
    m_frameLabel->setText(QString("frame %1%2, %3 s").arg(r->index).arg(of).arg(r->timestampS, 0, 'f', 2));
    if (runner && runner->recording()) m_recLabel->setText(QString("REC %1 frames").arg(runner->framesRecorded()));
    m_timeline->markEvent(r->index, !r->obstacles.empty());
    m_timeline->setCurrent(r->index);
    // The spheres only count what is inside the look-ahead; the ground path's grids say what lies further ahead
    // (on the sample at 2 m/s the look-ahead is 2.7 m and the status bar said "0 obstacles" for most of the clip).
    // What the frame found comes first: a narrow window shortens the line from its end, the timing.
    QString ahead;
    if (r->regions) {
        int blocked = 0, unknown = 0;
        double nearest = INFINITY;
        for (const auto& g : r->regions->grids) {
            if (g.blocked) ++blocked, nearest = std::min(nearest, g.zM);
            else if (!g.seen) ++unknown;  // unseen, or blocked but not confirmed over frames yet: never free
        }
        ahead = blocked ? QString("%1 of %2 grids blocked (nearest %3 m)")
                              .arg(blocked)
                              .arg(r->regions->grids.size())
                              .arg(nearest, 0, 'f', 1)
                        : QString("no grid blocked");
        if (unknown > 0) ahead += QString(", %1 unknown").arg(unknown);
        ahead += "  |  ";
    }
    m_statsLabel->setFullText(QString("%1%2 obstacle(s) within the look-ahead %3 m at %4 m/s  |  %5: %6 ms, %7 frames/s shown")
                                  .arg(ahead)
                                  .arg(r->obstacles.size())
                                  .arg(r->lookaheadM, 0, 'f', 2)
                                  .arg(r->speedMps, 0, 'f', 1)
                                  .arg(QString::fromStdString(r->matcherName))
                                  .arg(r->totalMs, 0, 'f', 1)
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
    if (!m_current->classes.empty()) {
        static const char* names[] = {"free", "road", "obstacle"};
        text += QString(", class %1").arg(names[std::min<int>(2, m_current->classes.at<std::uint8_t>(p.y(), p.x()))]);
    }
    m_hoverLabel->setText(text);
}

QString MainWindow::calibrationWarning() const { return m_calibrationLabel->text(); }

void MainWindow::showError(const QString& message) {
    m_messages->add(MessageLog::Severity::Error, message);
    statusBar()->showMessage("error: " + message + (message.contains('\n') ? "  (whole in View > Messages)" : ""), 10000);
}

void MainWindow::showWarning(const QString& message) {
    m_messages->add(MessageLog::Severity::Warning, message);
    statusBar()->showMessage("warning: " + message, 10000);
}

}  // namespace parallax::ui
