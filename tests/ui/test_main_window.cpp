// GUI tests under Xvfb: the window opens a clip, shows engine results, survives bad input.
#include <QApplication>
#include <dlfcn.h>
#include <opencv2/core.hpp>
#include <QDir>
#include <QDockWidget>
#include <QStatusBar>
#include <QFileInfo>
#include <QtTest/QtTest>
#include <filesystem>
#include <fstream>

#include <QSettings>
#include <QSignalSpy>
#include <QSlider>
#include <QSpinBox>

#include <QAbstractSpinBox>
#include <QComboBox>
#include <QLabel>
#include <QLineEdit>
#include <QStyle>
#include <QTabBar>
#include <QTabWidget>
#include <QToolButton>
#include "calib/self_mask_editor.hpp"
#include "capture/source_uri.hpp"
#include "capture/v4l2/device.hpp"
#include "config/config_io.hpp"
#include "config/registry.hpp"
#include "deploy/bundle.hpp"
#include "flight/flight_messages.hpp"
#include "main_window/main_window.hpp"
#include "main_window/message_log.hpp"
#include "params/parameter_panel.hpp"
#include "params/presets.hpp"
#include "pipeline/clip_score.hpp"
#include "sim/clip.hpp"
#include "sources/open_source_dialog.hpp"
#include "stereo/disparity_colormap.hpp"
#include "tune/tune_panel.hpp"
#include "views2d/compare_view.hpp"
#include "views2d/flight_link_view.hpp"
#include "views2d/image_view.hpp"
#include "views2d/mat_qimage.hpp"
#include "views2d/plot_axes.hpp"
#include "views2d/stage_images.hpp"
#include "views2d/timeline.hpp"
#include "views3d/scene_view.hpp"
#include "widgets/elided_label.hpp"

using namespace parallax;

class MainWindowTest : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() {
        m_dir = std::string(PARALLAX_UI_TEST_TMP) + "/clip";
        sim::SceneSpec spec;
        spec.frames = 4;
        QVERIFY(sim::writeClip(spec, m_dir).isOk());
    }

    void showsResultsOfTheEngine() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        openAndShow(window);
        if (QTest::currentTestFailed()) return;
        const QImage disparity = window.disparityView()->image();
        QVERIFY(!disparity.isNull());
        QCOMPARE(disparity.size(), QSize(320, 240));
        // Not blank: the disparity picture has many distinct colours.
        QSet<QRgb> colours;
        for (int y = 0; y < disparity.height(); y += 4)
            for (int x = 0; x < disparity.width(); x += 4) colours.insert(disparity.pixel(x, y));
        QVERIFY2(colours.size() > 20, qPrintable(QString("only %1 colours").arg(colours.size())));
        // The search the frames ran, in px and metres, under the disparity count (the sample: f B = 33.6 px m).
        QCOMPARE(window.parameterPanel()->row("stereo.num_disparities")->note(), QString("searching 0-63 px: 0.53 m and farther"));
        // ... shown as a line of its own under the row (in the label it wrapped the label to five lines).
        const QLabel* note = window.parameterPanel()->row("stereo.num_disparities")->findChild<QLabel*>("note");
        QVERIFY(note && note->isVisibleTo(window.parameterPanel()) && note->text() == "searching 0-63 px: 0.53 m and farther");
        QVERIFY(!window.parameterPanel()->row("stereo.num_disparities")->findChild<QLabel*>()->text().contains("searching"));
        QVERIFY(!window.parameterPanel()
                     ->row("stereo.min_disparity")
                     ->findChild<QLabel*>("note")
                     ->isVisibleTo(window.parameterPanel()));
        const QImage shot = window.grab().toImage();
        QVERIFY(shot.save(QString(PARALLAX_UI_TEST_TMP) + "/main_window.png"));
    }

    // Issue 17: after opening a source, playback ran while the button said Play; at the clip's end the button still
    // said Pause; a click on the seek slider's track moved the handle but not the frame.
    void playbackStateIsWhatTheToolbarSays() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        window.playAction()->setChecked(false);
        QVERIFY(window.openSource(QString::fromStdString("sample:" + m_dir)));
        QTest::qWait(500);
        QCOMPARE(window.framesShown(), std::int64_t{0});  // paused: the button says Play and nothing plays
        QVERIFY(!engine.runner()->playing());
        // Playing to the end without looping: the engine pauses, and so does the button.
        for (QAction* a : window.findChildren<QAction*>())
            if (a->text() == "Loop") a->setChecked(false);
        window.playAction()->setChecked(true);
        QTRY_VERIFY_WITH_TIMEOUT(!window.playAction()->isChecked(), 20000);
        QCOMPARE(window.playAction()->text(), QString("Play"));
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult() && window.currentResult()->index == 3, 10000);
        // A click on the slider's track, left of the handle: a page step back, and the frame follows.
        QSlider* slider = window.frameSlider();
        QVERIFY(slider->isEnabled());
        QTest::mouseClick(slider, Qt::LeftButton, {}, QPoint(4, slider->height() / 2));
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult()->index == slider->value(), 10000);
        QVERIFY(slider->value() < 3);
    }

    // Issue 17: nothing said which keys work, and the arrows, Home and End did nothing.
    void keysStepThroughTheClipAndAreListed() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        openAndShow(window, 1);
        if (QTest::currentTestFailed()) return;
        auto shownIs = [&](std::int64_t i) { return window.currentResult() && window.currentResult()->index == i; };
        window.activateWindow();  // window shortcuts need the active window
        QVERIFY(QTest::qWaitForWindowActive(&window));
        // What the user's key reaches first: the focus widget (a view at start, not an edit that would keep it).
        auto focused = [&]() -> QWidget* { return QApplication::focusWidget() ? QApplication::focusWidget() : &window; };
        QVERIFY2(!qobject_cast<QLineEdit*>(focused()), "an edit has the focus at start");
        QTest::keyClick(focused(), Qt::Key_Right);
        QTRY_VERIFY_WITH_TIMEOUT(shownIs(2), 10000);
        QTest::keyClick(focused(), Qt::Key_End);
        QTRY_VERIFY_WITH_TIMEOUT(shownIs(3), 10000);
        QTest::keyClick(focused(), Qt::Key_Home);
        QTRY_VERIFY_WITH_TIMEOUT(shownIs(0), 10000);
        QTest::keyClick(focused(), Qt::Key_Right);
        QTRY_VERIFY_WITH_TIMEOUT(shownIs(1), 10000);
        QTest::keyClick(focused(), Qt::Key_Left);
        QTRY_VERIFY_WITH_TIMEOUT(shownIs(0), 10000);
        // PgDn / PgUp: ten frames ahead or back, within the clip (4 frames here).
        QTest::keyClick(focused(), Qt::Key_PageDown);
        QTRY_VERIFY_WITH_TIMEOUT(shownIs(3), 10000);
        QTest::keyClick(focused(), Qt::Key_PageUp);
        QTRY_VERIFY_WITH_TIMEOUT(shownIs(0), 10000);
        // A focused parameter slider keeps its arrows: the parameter moves, the frame stays.
        ui::ParameterRow* row = window.parameterPanel()->row("guided.epsilon");
        QVERIFY(row && row->slider());
        window.parameterPanel()->setVisible(true);
        row->slider()->setFocus();
        QTRY_VERIFY_WITH_TIMEOUT(row->slider()->hasFocus(), 5000);
        const int before = row->slider()->value();
        QTest::keyClick(row->slider(), Qt::Key_Right);
        QCOMPARE(row->slider()->value(), before + row->slider()->singleStep());
        QTest::qWait(300);
        QVERIFY(shownIs(0));
        // Help > Keyboard shortcuts lists what the actions say.
        const QString list = window.shortcutList().join("\n");
        for (const char* expected : {"Space", "Right", "Home", "End", "PgDown", "Ctrl+Z", "Ctrl+B"})
            QVERIFY2(list.contains(expected), expected);
        // Help > First steps links into the documentation (the source tree's docs/ in this build).
        const QString docs = ui::MainWindow::documentationDir();
        QVERIFY2(QFileInfo::exists(docs + "/tuning.md"), qPrintable(docs));
        const QString steps = ui::MainWindow::firstStepsHtml(docs);
        QVERIFY(steps.contains(QUrl::fromLocalFile(docs + "/tuning.md").toString()));
        QVERIFY(steps.contains("PgUp"));
        QVERIFY(!ui::MainWindow::firstStepsHtml({}).contains("href"));  // nothing to link to: names only
        // Reset all says what it did.
        for (QAction* a : window.findChildren<QAction*>())
            if (a->text() == "Reset &all to defaults") a->trigger();
        QVERIFY(window.statusBar()->currentMessage().contains("reset"));
    }

    // Issue 17: presets. Shipped ones (resources/presets) and the user's own; applying one is one undo step and the
    // modified markers then compare with it; a broken user preset changes nothing and is reported by file and line.
    void presetsAreOneUndoStepAndTheReference() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        const QString userDir = QString(PARALLAX_UI_TEST_TMP) + "/presets";
        QDir(userDir).removeRecursively();
        window.presets() = ui::PresetLibrary(userDir);
        openAndShow(window, 1);
        if (QTest::currentTestFailed()) return;
        QStringList shipped;
        for (const ui::Preset& p : window.presets().list()) {
            QVERIFY2(!p.description.isEmpty(), qPrintable(p.name));
            const auto loaded = window.presets().load(p);
            QVERIFY2(loaded.config, qPrintable(QString::fromStdString(loaded.report())));
            QVERIFY2(config::crossCheck(*loaded.config).empty(), qPrintable(p.name));
            if (p.shipped) shipped << p.name;
        }
        QCOMPARE(shipped, (QStringList{"accurate", "fast", "indoor", "road"}));

        const int undoBefore = window.undoStack()->count();
        QVERIFY(window.applyPreset("accurate"));
        QCOMPARE(engine.config().stereo.algorithm, stereo::Algorithm::Sgm);
        QCOMPARE(window.undoStack()->count(), undoBefore + 1);
        QVERIFY(window.changesSinceLoaded().isEmpty());  // the preset is the reference now
        auto modified = [&](const char* key) { return window.parameterPanel()->row(key)->findChild<QLabel*>()->text().endsWith(QString::fromUtf8("•")); };
        QVERIFY(!modified("stereo.algorithm"));
        QVERIFY(window.statusBar()->currentMessage().contains("preset accurate applied"));
        window.undoStack()->undo();
        QCOMPARE(engine.config().stereo.algorithm, stereo::Algorithm::Census);
        QVERIFY(modified("stereo.algorithm"));  // differs from the preset, which is still the reference

        // The user's own: saved, listed after the shipped ones, applied by name; names are checked.
        config::PipelineConfig mine = engine.config();
        mine.census.window = 5;
        QVERIFY(window.applyChange(mine, "census.window = 5"));
        QVERIFY(window.savePreset("my street", false));
        QVERIFY(QFileInfo::exists(userDir + "/my street.yaml"));
        QVERIFY(!window.savePreset("my street", false));  // not replaced without asking
        QVERIFY(window.savePreset("my street", true));
        QVERIFY(!window.savePreset("fast", true));          // a shipped name
        QVERIFY(!window.savePreset("../escape", true));     // not a name
        QVERIFY(!window.savePreset("Fast", true));          // a shipped name in another case
        QVERIFY(!window.savePreset("road ", true));         // a trailing space would sit beside "road"
        QVERIFY(!window.savePreset("x\n", true));
        const auto list = window.presets().list();
        QCOMPARE(list.back().name, QString("my street"));
        QVERIFY(!list.back().shipped);
        QVERIFY(window.applyPreset("road"));
        QCOMPARE(engine.config().census.window, 9);
        QVERIFY(window.applyPreset("my street"));
        QCOMPARE(engine.config().census.window, 5);

        // A broken user preset: nothing applied, the problem named by file and line.
        { std::ofstream(userDir.toStdString() + "/broken.yaml") << "# broken\nschema_version: 1\ncensus:\n  window: 4\n"; }
        const config::PipelineConfig before = engine.config();
        QVERIFY(!window.applyPreset("broken"));
        QVERIFY(config::Registry::instance().differences(before, engine.config()).empty());
        QVERIFY2(window.messageLog()->entries().join("\n").contains("broken.yaml:4"), qPrintable(window.messageLog()->entries().join("\n")));
        QVERIFY(!window.applyPreset("no such preset"));
    }

    // Issue 17: at 1500x900 the parameter panel's reset column was clipped behind a scroll bar, at 1024x700 it showed
    // only labels and the dock tabs shrank to "Di...". From 1000x700 to 4K the window fits the screen, every parameter
    // row shows its editor inside the panel, and the tab titles are whole.
    void layoutFitsFromSmallScreensTo4K() {
        for (const QSize screen : {QSize(1000, 700), QSize(1024, 700), QSize(1280, 720), QSize(1920, 1080), QSize(3840, 2160)}) {
            ui::EngineBridge engine;
            ui::MainWindow window(engine);
            window.resize(screen);
            openAndShow(window);
            if (QTest::currentTestFailed()) return;
            QTest::qWait(100);
            const QString at = QString("at %1x%2").arg(screen.width()).arg(screen.height());
            QVERIFY2(window.width() <= screen.width() && window.height() <= screen.height(),
                     qPrintable(at + QString(": the window needs %1x%2").arg(window.minimumSizeHint().width()).arg(window.minimumSizeHint().height())));
            ui::ParameterPanel* panel = window.parameterPanel();
            // Every row fits the panel's width: no horizontal scroll bar hides the reset column.
            for (const ui::ParameterRow* row : panel->findChildren<ui::ParameterRow*>()) {
                const int right = row->mapTo(panel, QPoint(row->width(), 0)).x();
                QVERIFY2(right <= panel->width(), qPrintable(at + QString(": %1 ends at %2 of %3").arg(QString::fromStdString(row->entry().info.key)).arg(right).arg(panel->width())));
            }
            for (const char* key : {"stereo.num_disparities", "refine.texture_threshold", "ground.farthest_m"}) {
                QWidget* editor = panel->row(key)->editor();
                QVERIFY2(editor->width() >= 80, qPrintable(at + ": " + key + "'s number has no room"));
            }
            for (const QTabBar* bar : window.findChildren<QTabBar*>()) {
                if (!bar->isVisible()) continue;
                for (int i = 0; i < bar->count(); ++i)
                    QVERIFY2(bar->tabRect(i).width() >= bar->fontMetrics().horizontalAdvance(bar->tabText(i)),
                             qPrintable(at + ": tab " + bar->tabText(i) + " is cut"));
            }
            // The status line stays inside its bar, shortened from its end (the timing) with the whole line as its
            // tooltip; before, the window's edge cut it mid-word at 1000 px. What the frame found comes first.
            const QStatusBar* status = window.statusBar();
            for (const QLabel* label : status->findChildren<QLabel*>()) {
                if (!label->isVisible() || label->text().isEmpty()) continue;
                const QRect inBar(label->mapTo(status, QPoint(0, 0)), label->size());
                QVERIFY2(status->rect().contains(inBar),
                         qPrintable(at + ": '" + label->text() + "' lies outside the status bar"));
                QVERIFY2(label->contentsRect().width() >= label->fontMetrics().horizontalAdvance(label->text()),
                         qPrintable(at + ": '" + label->text() + "' is cut"));
            }
            const auto* line = status->findChild<ui::ElidedLabel*>();
            QVERIFY(line && line->isVisible());
            if (screen.width() == 1000) QVERIFY2(line->elided(), qPrintable(line->text()));
            QVERIFY2(line->fullText().contains("grid"), qPrintable(line->fullText()));
            QVERIFY2(line->fullText().indexOf("grid") < line->fullText().indexOf("ms"), qPrintable(line->fullText()));
            QCOMPARE(line->toolTip(), line->elided() ? line->fullText() : QString());
            // The 3D view's controls keep their labels whole (they wrap onto a second row in a narrow dock; at 1280x720
            // they were elided to "Top-dowr" and "colour: intens"), and its info lines stay in view under them.
            window.findChild<QDockWidget*>("view.3d")->raise();
            QTest::qWait(100);
            ui::SceneView* scene = window.sceneView();
            for (QWidget* control : scene->findChildren<QWidget*>()) {
                if (!control->isVisible() || !(qobject_cast<QToolButton*>(control) || qobject_cast<QComboBox*>(control) ||
                                               qobject_cast<QAbstractSpinBox*>(control) || qobject_cast<QLabel*>(control)))
                    continue;
                const QRect inScene(control->mapTo(scene, QPoint(0, 0)), control->size());
                QVERIFY2(control->width() >= control->sizeHint().width() || qobject_cast<QLabel*>(control),
                         qPrintable(at + ": a 3D control is " + QString::number(control->width()) + " px of its " +
                                    QString::number(control->sizeHint().width())));
                QVERIFY2(scene->rect().contains(inScene), qPrintable(at + ": a 3D control lies outside the view"));
            }
            QVERIFY(window.grab().toImage().save(QString(PARALLAX_UI_TEST_TMP) + QString("/layout-%1x%2.png").arg(screen.width()).arg(screen.height())));
        }
    }

    void annotationsKeepTheirSizeOnScreenWhateverTheImagesResolution() {
        // The grid band and the labels are drawn by the view at the screen's scale: a 1344-column street image shown
        // 480 px wide drew them into the image 5 px tall.
        ui::ImageView view("annotated");
        view.resize(480, 360);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        const int expected = view.fontMetrics().height() + 2;
        for (const QSize size : {QSize(320, 240), QSize(1344, 391), QSize(2560, 720)}) {
            QImage image(size, QImage::Format_RGB32);
            image.fill(QColor(40, 40, 40));
            view.setImage(image);
            ui::ImageAnnotations a;
            a.band.push_back({0, size.width() / 2, QColor(255, 0, 0), "12.3"});
            a.labels.push_back({QRectF(size.width() * 0.6, size.height() * 0.5, 10, 10), "#1 2.0 m", QColor(0, 255, 0),
                                ui::ImageAnnotations::Label::Place::Above});
            view.setAnnotations(a);
            const QImage shot = view.grab().toImage();
            // Down the band's cell away from its text, and down the label's box: rows of red, rows with green text.
            const int bandColumn = view.widgetPointOf(QPointF(size.width() / 32.0, 0)).x();
            int red = 0;
            for (int y = 0; y < shot.height(); ++y) red += shot.pixel(bandColumn, y) == qRgb(255, 0, 0);
            QCOMPARE(red, expected);
            int greenRows = 0;
            for (int y = 0; y < shot.height(); ++y) {
                bool green = false;
                for (int x = 0; x < shot.width() && !green; ++x)
                    green = qGreen(shot.pixel(x, y)) > 150 && qRed(shot.pixel(x, y)) < 100;
                greenRows += green;
            }
            QVERIFY2(greenRows >= view.fontMetrics().ascent() / 2 && greenRows <= expected,
                     qPrintable(QString("%1 rows of label text at %2x%3").arg(greenRows).arg(size.width()).arg(size.height())));
        }
    }

    // Issue 17: no reset layout, docks did not remember their place, a dock brought back stayed behind its tabs.
    void layoutIsRememberedAndResets() {
        const QString file = QString(PARALLAX_UI_TEST_TMP) + "/layout.ini";
        QFile::remove(file);
        {
            ui::EngineBridge engine;
            ui::MainWindow window(engine);
            window.show();
            QVERIFY(QTest::qWaitForWindowExposed(&window));
            auto* perf = window.findChild<QDockWidget*>("view.performance");
            auto* params = window.findChild<QDockWidget*>("panel.parameters");
            QVERIFY(perf && params);
            // A left view made wider than the default share: its width must survive the next start's first show.
            auto* left = window.findChild<QDockWidget*>("view.left");
            window.resizeDocks({left}, {left->width() + 150}, Qt::Horizontal);
            QTest::qWait(50);
            m_savedLeftWidth = left->width();
            params->hide();
            perf->setFloating(true);
            QSettings settings(file, QSettings::IniFormat);
            window.saveLayout(settings);
        }
        {
            ui::EngineBridge engine;
            ui::MainWindow window(engine);
            QSettings settings(file, QSettings::IniFormat);
            QVERIFY(window.restoreLayout(settings));
            window.show();
            QVERIFY(QTest::qWaitForWindowExposed(&window));
            auto* perf = window.findChild<QDockWidget*>("view.performance");
            auto* params = window.findChild<QDockWidget*>("panel.parameters");
            QVERIFY(!params->isVisible());
            QVERIFY(perf->isFloating());
            QTest::qWait(50);
            QCOMPARE(window.findChild<QDockWidget*>("view.left")->width(), m_savedLeftWidth);  // not resized to the default
            window.resetLayout();
            QTRY_VERIFY(params->isVisible());
            QVERIFY(!perf->isFloating());
            // A dock brought back from the View menu comes to the front of its tabs.
            auto* topDown = window.findChild<QDockWidget*>("view.topdown");
            topDown->toggleViewAction()->trigger();  // hide
            QVERIFY(!topDown->isVisible());
            QTest::qWait(50);  // an event-loop pass while hidden, as for a user
            topDown->toggleViewAction()->trigger();  // show again
            QTRY_VERIFY(!topDown->visibleRegion().isEmpty());
        }
    }

    // Issue 17: the SAD window looked active while census was selected, and the manual speed while telemetry won.
    void keysThatDoNothingAreGreyedWithTheReason() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        openAndShow(window);  // the sample clip has telemetry: its speed overrides the manual one
        if (QTest::currentTestFailed()) return;
        ui::ParameterPanel* panel = window.parameterPanel();
        ui::ParameterRow* sad = panel->row("sad.window");
        QVERIFY(sad->inactive());
        QVERIFY(!sad->slider()->isEnabled());
        QVERIFY(sad->toolTip().contains("now stereo.algorithm census"));
        QVERIFY(!panel->row("census.window")->inactive());
        QTRY_VERIFY_WITH_TIMEOUT(panel->row("threshold.manual_speed_mps")->inactive(), 10000);
        QVERIFY(panel->row("threshold.manual_speed_mps")->toolTip().contains("telemetry"));
        config::PipelineConfig next = engine.config();
        next.stereo.algorithm = stereo::Algorithm::Sad;
        QVERIFY(window.applyChange(next, "test"));
        QVERIFY(!sad->inactive());
        QVERIFY(panel->row("census.window")->inactive());
    }

    void nominalCalibrationIsShownAndNotExported() {
        // A pair without calibration: a persistent warning says the depths are nominal, and no bundle is made of
        // it; the same pair with its calibration (parallax --calibration) clears the warning.
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        const QString pair = QString::fromStdString("pair:" + m_dir + "/left/000000.png," + m_dir + "/right/000000.png");
        QVERIFY(window.openSource(pair));
        QVERIFY(window.calibrationWarning().contains("Nominal calibration"));
        QVERIFY(window.windowTitle().contains("nominal calibration"));
        const QString bundle = QString(PARALLAX_UI_TEST_TMP) + "/nominal-bundle";
        QVERIFY(!window.exportBundle(bundle));
        QVERIFY(window.statusBar()->currentMessage().contains("no calibration"));
        QVERIFY(!QFileInfo::exists(bundle));
        QVERIFY(window.openSource(pair, QString::fromStdString(m_dir + "/calibration.yaml")));
        QVERIFY(window.calibrationWarning().isEmpty());
    }

    void badSourceAndConfigKeepTheRunningState() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        QVERIFY(window.openSource(QString::fromStdString("sample:" + m_dir)));
        QVERIFY(!window.openSource("seq:/nonexistent/a,/nonexistent/b"));
        QVERIFY(window.statusBar()->currentMessage().contains("/nonexistent/a"));
        QCOMPARE(QString::fromStdString(engine.sourceUri()), QString::fromStdString("sample:" + m_dir));
        const std::string bad = std::string(PARALLAX_UI_TEST_TMP) + "/bad.yaml";
        std::ofstream(bad) << "schema_version: 1\nstereo:\n  num_disparities: 9999\n";
        QVERIFY(!window.loadConfig(QString::fromStdString(bad)));
        QVERIFY(window.statusBar()->currentMessage().contains("bad.yaml:3:20"));
        // Issue 17: a file with several problems was one truncated status-bar line that vanished; the Messages dock
        // keeps every one of them whole.
        const std::string several = std::string(PARALLAX_UI_TEST_TMP) + "/several.yaml";
        std::ofstream(several) << "schema_version: 1\nstereo:\n  num_disparities: 9999\n  min_disparity: 500\nsad:\n  windw: 7\n";
        QVERIFY(!window.loadConfig(QString::fromStdString(several)));
        const QString logged = window.messageLog()->entries().join("\n");
        for (const char* where : {"several.yaml:3:", "several.yaml:4:", "several.yaml:6:"}) QVERIFY2(logged.contains(where), qPrintable(logged));
        QVERIFY(window.messageLog()->warningsAndErrors() >= 2);
        QCOMPARE(engine.config().stereo.numDisparities, config::PipelineConfig{}.stereo.numDisparities);
        const std::int64_t before = window.framesShown();
        QTRY_VERIFY_WITH_TIMEOUT(window.framesShown() > before, 10000);  // still running
        QVERIFY(window.playAction()->isChecked());
        // With nothing open before, a refused source leaves nothing playing, and the button says so.
        ui::EngineBridge fresh;
        ui::MainWindow empty(fresh);
        QVERIFY(!empty.openSource("seq:/nonexistent/a,/nonexistent/b"));
        QVERIFY(!empty.playAction()->isChecked());
    }

    void parameterPanelIsTheRegistry() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        ui::ParameterPanel* panel = window.parameterPanel();
        // Every registry key has a row with an editor; none is hand-listed.
        for (const auto& e : config::Registry::instance().entries()) {
            ui::ParameterRow* row = panel->row(e.info.key);
            QVERIFY2(row && row->editor(), e.info.key.c_str());
            QVERIFY(row->toolTip().contains(QString::fromStdString(e.info.help)));
        }
        // Odd-only windows: every slider position is an odd value inside the range, in steps of 2.
        ui::ParameterRow* sad = panel->row("sad.window");
        QVERIFY(sad->slider());
        for (int pos = 0; pos < sad->sliderPositions(); ++pos) {
            const auto v = std::get<long long>(sad->valueAtSlider(pos));
            QVERIFY2(v % 2 == 1 && v >= sad->entry().info.min && v <= sad->entry().info.max, qPrintable(QString::number(v)));
            if (pos > 0) QCOMPARE(v - std::get<long long>(sad->valueAtSlider(pos - 1)), 2LL);
        }
        // Dragging the slider changes the engine's config; releasing makes one undo step; undo restores.
        QVERIFY(window.openSource(QString::fromStdString("sample:" + m_dir)));
        const int original = engine.config().sad.window;
        sad->slider()->setSliderDown(true);
        sad->slider()->setValue(sad->sliderPositionOf(11LL));
        QCOMPARE(engine.config().sad.window, 11);  // live while dragging
        sad->slider()->setValue(sad->sliderPositionOf(13LL));
        QCOMPARE(engine.config().sad.window, 13);
        sad->slider()->setSliderDown(false);  // release
        QCOMPARE(window.undoStack()->count(), 1);
        QVERIFY(window.changesSinceLoaded().join(" ").contains("sad.window: 7 -> 13"));
        window.undoStack()->undo();
        QCOMPARE(engine.config().sad.window, original);
        QCOMPARE(std::get<long long>(sad->entry().get(panel->config())), static_cast<long long>(original));
        window.undoStack()->redo();
        QCOMPARE(engine.config().sad.window, 13);
        // The spin box goes through the same door: a value the registry coerces lands odd.
        auto* spin = qobject_cast<QSpinBox*>(sad->editor());
        QVERIFY(spin);
        spin->setValue(8);
        QVERIFY(engine.config().sad.window % 2 == 1);
        // The wheel over an editor without the focus changes nothing (it scrolls the panel); with the focus it does.
        ui::ParameterRow* census = panel->row("census.window");
        QSlider* slider = census->slider();
        QVERIFY(slider);
        window.activateWindow();
        slider->clearFocus();
        const int position = slider->value();
        const int steps = window.undoStack()->count();
        auto wheel = [](QWidget* w, int delta = -120) {  // down: towards smaller values (11 is census.window's largest)
            QWheelEvent e(QPointF(5, 5), w->mapToGlobal(QPoint(5, 5)), QPoint(), QPoint(0, delta), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
            QApplication::sendEvent(w, &e);
        };
        wheel(slider);
        wheel(census->editor());
        QCOMPARE(slider->value(), position);
        QCOMPARE(window.undoStack()->count(), steps);
        // A typed value applies once, on Enter: one undo step, not one per keystroke.
        auto* windowSpin = qobject_cast<QSpinBox*>(census->editor());
        QVERIFY(windowSpin);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        windowSpin->setFocus();
        windowSpin->selectAll();
        QTest::keyClicks(windowSpin, "11");
        QCOMPARE(window.undoStack()->count(), steps);  // "1" and "11" typed: nothing applied yet
        QTest::keyClick(windowSpin, Qt::Key_Return);
        QCOMPARE(engine.config().census.window, 11);
        QCOMPARE(window.undoStack()->count(), steps + 1);
        // Ctrl+Z undoes the last change even while a spin box has the focus; a click on a view takes the focus away.
        QApplication::setActiveWindow(&window);
        windowSpin->setFocus();
        QTRY_VERIFY(windowSpin->hasFocus());
        QTest::keyClick(windowSpin, Qt::Key_Z, Qt::ControlModifier);
        QCOMPARE(window.undoStack()->count() - window.undoStack()->index(), 1);  // undone
        QVERIFY(engine.config().census.window != 11);
        QTest::keyClick(windowSpin, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
        QCOMPARE(engine.config().census.window, 11);  // redone
        QTest::mouseClick(window.disparityView(), Qt::LeftButton);
        QTRY_VERIFY(!windowSpin->hasFocus());
        slider->setFocus();
        QTRY_VERIFY(slider->hasFocus());
        const int at = slider->value();
        wheel(slider);
        QVERIFY(slider->value() != at);  // focused: the wheel is the slider's (so the checks above could fail)
        // Export writes a bundle that fly accepts.
        const QString bundle = QString(PARALLAX_UI_TEST_TMP) + "/gui-bundle";
        QVERIFY(window.exportBundle(bundle));
        auto read = deploy::readBundle(bundle.toStdString());
        QVERIFY2(read.isOk(), read.isOk() ? "" : read.error().c_str());
        QCOMPARE(read->config.sad.window, engine.config().sad.window);
    }

    void everyStageViewGetsItsImage() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        openAndShow(window);
        if (QTest::currentTestFailed()) return;
        const auto r = window.currentResult();
        QVERIFY(r);
        QVERIFY(r->regions.has_value());  // ground path on by default: the top-down view has regions to draw
        QCOMPARE(r->regions->sectorsCm.size(), std::size_t(72));
        for (auto* dock : window.findChildren<QDockWidget*>()) {
            dock->raise();
            QTest::qWait(50);
            // An image view raised gets its picture (background tabs are drawn when they come to the front).
            if (auto* view = qobject_cast<ui::ImageView*>(dock->widget()))
                QTRY_VERIFY2_WITH_TIMEOUT(!view->image().isNull(), qPrintable(dock->objectName()), 5000);
            const QImage shot = dock->grab().toImage();
            QVERIFY(shot.save(QString(PARALLAX_UI_TEST_TMP) + "/" + dock->objectName() + ".png"));
        }
        // U-disparity: one column per image column, stretched rows of the matcher's disparities.
        auto* udisp = qobject_cast<ui::ImageView*>(window.findChild<QDockWidget*>("view.udisparity")->widget());
        QVERIFY(udisp);
        // Framed with axes: wider than the image's columns (tick numbers on the left) and taller than its disparities.
        QVERIFY(udisp->image().width() > r->disparity.disparity16.cols);
        QVERIFY(udisp->image().height() > r->disparity.numDisparities);
        QCOMPARE(ui::niceTickStep(20, 5), 5.0);
        QCOMPARE(ui::niceTickStep(7.3, 5), 2.0);
        QCOMPARE(ui::niceTickStep(0.9, 4), 0.5);
        // Sensor cones only for the sensors that gave a reading: a scene without range sensors shows none.
        QVERIFY(!r->culling.empty());  // the sample carries an ultrasonic and a ToF track
        const QImage plain = ui::toQImage(r->rectifiedLeft).convertToFormat(QImage::Format_RGB32);
        QVERIFY(ui::withSensorCones(plain, *r, engine.config()) != plain);
        QCOMPARE(ui::sensorConeLabels(*r, engine.config()).size(), r->culling.size());
        pipeline::FrameResult noSensors = *r;
        noSensors.culling.clear();
        QCOMPARE(ui::withSensorCones(plain, noSensors, engine.config()), plain);
        QVERIFY(ui::sensorConeLabels(noSensors, engine.config()).empty());
        // The ground path's blocked grids along the left view's bottom (what lies beyond the look-ahead too).
        QVERIFY(std::any_of(r->regions->grids.begin(), r->regions->grids.end(), [](const auto& g) { return g.blocked; }));
        const auto band = ui::gridBand(*r, engine.config().ground.farthestM);
        QVERIFY(std::any_of(band.begin(), band.end(), [](const auto& cell) { return !cell.label.isEmpty(); }));
        pipeline::FrameResult noGround = *r;
        noGround.regions.reset();
        QVERIFY(ui::gridBand(noGround, engine.config().ground.farthestM).empty());
    }

    void threeDViewShowsCloudSpheresAndRegions() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        openAndShow(window);
        if (QTest::currentTestFailed()) return;
        auto* dock = window.findChild<QDockWidget*>("view.3d");
        QVERIFY(dock);
        dock->raise();
        ui::SceneView* scene = window.sceneView();
        window.showFramePaused(3);  // the last frame: nearest to the boxes
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult() && window.currentResult()->index == 3, 10000);
        QTRY_COMPARE_WITH_TIMEOUT(scene->cloudFrame(), std::int64_t(3), 10000);
        const auto r = window.currentResult();
        QVERIFY2(scene->cloudPointCount() > 500, qPrintable(QString("%1 points").arg(scene->cloudPointCount())));
        QCOMPARE(scene->sphereCount(), static_cast<int>(r->obstacles.size()));
        QVERIFY(r->regions.has_value());
        const int blocked = static_cast<int>(std::count_if(r->regions->grids.begin(), r->regions->grids.end(), [](const auto& g) { return g.blocked; }));
        QCOMPARE(scene->regionCount(), blocked);
        // What the 3D area shows follows the frame without anything else asking for a render (VTK's widget
        // paints its last render only: a stale view once went unnoticed here because snapshots render).
        const QImage shownAt3 = scene->shownImage();
        window.showFramePaused(1);
        QTRY_COMPARE_WITH_TIMEOUT(scene->cloudFrame(), std::int64_t(1), 10000);
        QTest::qWait(100);
        QVERIFY2(scene->shownImage() != shownAt3, "the 3D view still shows frame 3 after frame 1 was drawn");
        window.showFramePaused(3);
        QTRY_COMPARE_WITH_TIMEOUT(scene->cloudFrame(), std::int64_t(3), 10000);
        QTest::qWait(100);
        const QImage oblique = scene->snapshot();
        QVERIFY(!oblique.isNull());
        QVERIFY(oblique.save(QString(PARALLAX_UI_TEST_TMP) + "/view_3d.png"));
        QVERIFY2(drawnFraction(oblique) > 0.05, qPrintable(QString("only %1 of the 3D view drawn").arg(drawnFraction(oblique))));
        scene->applyPreset(ui::SceneView::Preset::TopDown);
        const QImage top = scene->snapshot();
        QVERIFY(top.save(QString(PARALLAX_UI_TEST_TMP) + "/view_3d_top_down.png"));
        QVERIFY(top != oblique);  // the preset moved the camera
        QVERIFY(drawnFraction(top) > 0.02);
        const QString pcd = QString(PARALLAX_UI_TEST_TMP) + "/frame3.pcd";
        QVERIFY(scene->saveCloud(pcd).isOk());
        QVERIFY(QFileInfo(pcd).size() > static_cast<qint64>(scene->cloudPointCount()) * 16);
        // Issue 17: a parameter change on a paused frame updated the spheres and regions but left the cloud stale
        // until the next step. Now the cloud follows the recomputed result of the same frame.
        const auto before = window.currentResult();
        config::PipelineConfig changed = engine.config();
        changed.stereo.numDisparities = changed.stereo.numDisparities == 64 ? 48 : 64;  // other disparities: other points
        QVERIFY(window.applyChange(changed, "test"));
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult()->configGeneration != before->configGeneration, 10000);
        QCOMPARE(window.currentResult()->index, std::int64_t(3));
        QTRY_COMPARE_WITH_TIMEOUT(scene->cloudGeneration(), window.currentResult()->configGeneration, 10000);
        QCOMPARE(scene->cloudFrame(), std::int64_t(3));
        // A frame past the clip's end (parallax --frame 99) shows the last and says so; it was silently frame 0.
        window.showFramePaused(1);
        QTRY_COMPARE_WITH_TIMEOUT(window.currentResult()->index, std::int64_t(1), 10000);
        QVERIFY(!window.showFramePaused(99));
        QVERIFY2(window.messageLog()->lastMessage().contains("frame 99 is not in the clip (frames 0-3): showing frame 3"),
                 qPrintable(window.messageLog()->lastMessage()));
        QTRY_COMPARE_WITH_TIMEOUT(window.currentResult()->index, std::int64_t(3), 10000);
    }

    void thresholdSliderReachesTheEngineAndChangesTheViews() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        openAndShow(window, 3);
        if (QTest::currentTestFailed()) return;
        auto* threshold = window.findChild<QDockWidget*>("view.threshold");
        QVERIFY(threshold);
        threshold->raise();
        auto white = [](const QImage& im) {
            int n = 0;
            for (int y = 0; y < im.height(); ++y)
                for (int x = 0; x < im.width(); ++x) n += qGray(im.pixel(x, y)) > 128;
            return n;
        };
        const auto before = window.currentResult();
        const int maskBefore = cv::countNonZero(before->obstacleMask);
        // The view shows this result's mask (pixels nearer than the look-ahead distance).
        QTRY_COMPARE_WITH_TIMEOUT(white(window.thresholdView()->image()), maskBefore, 5000);
        // A longer look-ahead (threshold.margin_m, with a slider) takes in more of the scene on the paused frame.
        ui::ParameterRow* margin = window.parameterPanel()->row("threshold.margin_m");
        QVERIFY(margin && margin->slider());
        const double old = engine.config().threshold.marginM;
        margin->slider()->setValue(margin->sliderPositionOf(old + 4.0));
        QVERIFY(engine.config().threshold.marginM > old + 3.0);  // the engine has the new value at once
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult()->configGeneration != before->configGeneration, 10000);  // recomputed while paused
        const auto after = window.currentResult();
        QCOMPARE(after->index, before->index);
        QVERIFY(after->lookaheadM > before->lookaheadM + 3.0);
        const int maskAfter = cv::countNonZero(after->obstacleMask);
        QVERIFY2(maskAfter > maskBefore, qPrintable(QString("%1 -> %2 pixels").arg(maskBefore).arg(maskAfter)));
        QTRY_COMPARE_WITH_TIMEOUT(white(window.thresholdView()->image()), maskAfter, 5000);  // and the view shows it
        // Issue 17: obstacle colours changed on every recompute. Colours are by id, and the same frame recomputed
        // keeps its obstacles' ids: an obstacle at the same place keeps its colour.
        QVERIFY(!before->obstacles.empty());  // frame 3 is near the boxes
        auto idNear = [](const pipeline::FrameResult& r, const cv::Point2d& at) {
            for (const auto& o : r.obstacles)
                if (std::hypot(o.center2d.x - at.x, o.center2d.y - at.y) < 10) return o.id;
            return -1;
        };
        int matched = 0;
        for (const auto& o : before->obstacles)
            if (const int id = idNear(*after, o.center2d); id >= 0) {
                ++matched;
                QCOMPARE(ui::idColour(id), ui::idColour(o.id));
            }
        QVERIFY(matched > 0);
    }

    // Issue 17: the dock widths shifted while playing (a view's size followed what it showed).
    void dockWidthsStayWhilePlaying() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        window.resize(1280, 720);
        openAndShow(window);
        if (QTest::currentTestFailed()) return;
        QTest::qWait(300);
        auto widths = [&] {
            QList<int> w;
            for (const char* name : {"view.left", "view.right", "view.disparity", "view.obstacles", "panel.parameters"})
                w << window.findChild<QDockWidget*>(name)->width();
            return w;
        };
        const QList<int> before = widths();
        const auto shown = window.framesShown();
        QTRY_VERIFY_WITH_TIMEOUT(window.framesShown() >= shown + 12, 15000);  // the 4-frame clip loops three times
        QCOMPARE(widths(), before);
    }

    void disparityLegendAndEpipolarLines() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        openAndShow(window, 1);
        if (QTest::currentTestFailed()) return;
        QTRY_VERIFY_WITH_TIMEOUT(!window.disparityView()->legend().isNull(), 5000);
        const QImage legend = window.disparityView()->legend();
        // Its labels are in the view's font, drawn 1:1: two lines of text under the bar, whatever the view's size.
        QVERIFY(legend.width() <= window.disparityView()->width());
        QVERIFY2(legend.height() >= 16 + 2 * window.disparityView()->fontMetrics().height(),
                 qPrintable(QString::number(legend.height())));
        // The bar's ends are the view's colours of the nearest and farthest disparity of the matcher's range.
        const auto& d = window.currentResult()->disparity;
        stereo::DisparityMap ends;
        ends.minDisparity = d.minDisparity;
        ends.numDisparities = d.numDisparities;
        ends.disparity16 = (cv::Mat_<std::int16_t>(1, 2) << d.minDisparity * stereo::kDisparityScale,
                            (d.minDisparity + d.numDisparities - 1) * stereo::kDisparityScale);
        ends.valid = cv::Mat(1, 2, CV_8U, cv::Scalar(255));
        const cv::Mat bgr = stereo::colorizeDisparity(ends);
        auto same = [](QRgb a, cv::Vec3b b) { return std::abs(qRed(a) - b[2]) + std::abs(qGreen(a) - b[1]) + std::abs(qBlue(a) - b[0]) <= 6; };
        QVERIFY(same(legend.pixel(10, 6), bgr.at<cv::Vec3b>(0, 0)));
        QVERIFY(same(legend.pixel(legend.width() - 11, 6), bgr.at<cv::Vec3b>(0, 1)));
        // Epipolar lines: toggling them changes the left view and leaves the source pixels elsewhere alone.
        const QImage plain = window.leftView()->image();
        window.epipolarAction()->setChecked(true);
        const QImage lined = window.leftView()->image();
        QVERIFY(lined != plain);
        int changedRows = 0;
        for (int y = 0; y < lined.height(); ++y)
            if (lined.pixel(lined.width() / 2, y) != plain.convertToFormat(QImage::Format_RGB32).pixel(plain.width() / 2, y)) ++changedRows;
        QVERIFY2(changedRows >= 8 && changedRows <= 24, qPrintable(QString("%1 rows changed").arg(changedRows)));
        window.epipolarAction()->setChecked(false);
    }

    void openDialogComposesTheUriOfEachKindOfSource() {
        ui::OpenSourceDialog d("sample:");
        std::size_t cameras = 0;
        for (const auto& dev : capture::v4l2::listDevices()) cameras += dev.canCapture ? 1 : 0;
        QCOMPARE(d.devices().size(), cameras);  // the camera page lists exactly the capture devices present
        d.pages()->setCurrentIndex(2);
        QTest::keyClicks(d.field("seq.left"), "/data/l");
        QTest::keyClicks(d.field("seq.right"), "/data/r");
        QCOMPARE(d.uri(), QString("seq:/data/l,/data/r"));
        d.pages()->setCurrentIndex(3);
        QTest::keyClicks(d.field("video.file"), "/v/flight.mkv");
        QCOMPARE(d.uri(), QString("video:/v/flight.mkv?layout=sbs"));
        auto* layout = d.pages()->widget(3)->findChild<QComboBox*>();
        QVERIFY(layout);
        layout->setCurrentIndex(1);
        QCOMPARE(d.uri(), QString("video:/v/flight.mkv?layout=tb"));
        QTest::keyClicks(d.field("calibration"), "/c.yaml");
        QCOMPARE(d.uri(), QString("video:/v/flight.mkv?layout=tb&calibration=/c.yaml"));
        d.pages()->setCurrentIndex(0);
        QCOMPARE(d.uri(), QString("sample:?calibration=/c.yaml"));
        // Every composed URI parses as the engine reads it.
        QVERIFY(capture::parseSourceUri(d.uri().toStdString()).isOk());
        // The sequence page takes a timestamps file (instead of a frame rate).
        d.pages()->setCurrentIndex(2);
        QTest::keyClicks(d.field("seq.timestamps"), "/data/times.csv");
        QCOMPARE(d.uri(), QString("seq:/data/l,/data/r?timestamps=/data/times.csv&calibration=/c.yaml"));
        QVERIFY(capture::parseSourceUri(d.uri().toStdString()).isOk());
        // The vehicle's own parts in view (a self mask) travel in the URI too.
        QTest::keyClicks(d.field("self_mask"), "/m.yaml");
        QCOMPARE(d.uri(), QString("seq:/data/l,/data/r?timestamps=/data/times.csv&calibration=/c.yaml&self_mask=/m.yaml"));
        ui::OpenSourceDialog masked(d.uri());
        QCOMPARE(masked.field("self_mask")->text(), QString("/m.yaml"));

        // Opened on the source in use, the dialog shows its page filled in, and the URI is left as it was.
        const QString current = "seq:/k/I1_*.png,/k/I2_*.png?timestamps=/k/t.csv&calibration=/k/calib.txt";
        ui::OpenSourceDialog again(current);
        QCOMPARE(again.pages()->currentIndex(), 2);
        QCOMPARE(again.field("seq.left")->text(), QString("/k/I1_*.png"));
        QCOMPARE(again.field("seq.right")->text(), QString("/k/I2_*.png"));
        QCOMPARE(again.field("seq.timestamps")->text(), QString("/k/t.csv"));
        QCOMPARE(again.field("calibration")->text(), QString("/k/calib.txt"));
        QCOMPARE(again.uri(), current);
        // A frame rate given (its spin box must not compose another URI while filling), and a glob's '?' in a path.
        const QString withRate = "seq:/l/*.png,/r/img_?.png?fps=20";
        ui::OpenSourceDialog rate(withRate);
        QCOMPARE(rate.uri(), withRate);
        QCOMPARE(rate.field("seq.right")->text(), QString("/r/img_?.png"));
        ui::OpenSourceDialog pair("pair:/a.png,/b.png");
        QCOMPARE(pair.pages()->currentIndex(), 1);
        QCOMPARE(pair.field("pair.right")->text(), QString("/b.png"));
    }

    void aSelfMaskIsHatchedOnTheViewsAndSaidInTheMessages() {
        // The sample clip is 320x240; the mask covers its right view's bottom 40 rows.
        const std::string mask = std::string(PARALLAX_UI_TEST_TMP) + "/self_mask.yaml";
        std::ofstream(mask) << "self_mask_right:\n  - [0, 200, 320, 200, 320, 240, 0, 240]\n";
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        QVERIFY(window.openSource(QString::fromStdString("sample:" + m_dir), {}, QString::fromStdString(mask)));
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QTRY_VERIFY_WITH_TIMEOUT(window.framesShown() >= 2, 10000);
        window.showFramePaused(1);
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult() && window.currentResult()->index == 1, 10000);
        QVERIFY(window.currentResult()->selfMaskLeft.empty());
        QCOMPARE(cv::countNonZero(window.currentResult()->selfMaskRight), 320 * 40);  // rows 200-239, the outline included
        QVERIFY(window.messageLog()->entries().join("\n").contains("in force, disparities that see the vehicle are dropped"));
        // The mask goes into the URI, so Open recent and the Open source dialog reopen it with the mask.
        QVERIFY(QString::fromStdString(engine.sourceUri()).endsWith("?self_mask=" + QString::fromStdString(mask)));
        QCOMPARE(ui::RecentSources::list().value(0), QString::fromStdString(engine.sourceUri()));
        window.raiseView("right");
        QTRY_VERIFY_WITH_TIMEOUT(!window.rightView()->image().isNull(), 5000);
        const QImage hatched = window.rightView()->image().convertToFormat(QImage::Format_RGB32);
        window.selfMaskAction()->setChecked(false);
        const QImage plain = window.rightView()->image().convertToFormat(QImage::Format_RGB32);
        // Hatched only inside the mask: the rows above it are the camera image, the rows in it differ.
        QVERIFY(hatched.pixel(100, 100) == plain.pixel(100, 100));
        int changed = 0;
        for (int x = 0; x < 320; ++x) changed += hatched.pixel(x, 220) != plain.pixel(x, 220);
        QVERIFY2(changed > 300, qPrintable(QString("%1 of 320 pixels hatched").arg(changed)));
        window.selfMaskAction()->setChecked(true);
    }

    void aSelfMaskIsDrawnOnTheViewsSavedAndApplied() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        QVERIFY(!window.startDrawingSelfMask());  // nothing to draw on yet
        QVERIFY(window.openSource(QString::fromStdString("sample:" + m_dir)));
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QTRY_VERIFY_WITH_TIMEOUT(window.framesShown() >= 2, 10000);
        window.showFramePaused(1);
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult() && window.currentResult()->index == 1, 10000);
        QVERIFY(window.startDrawingSelfMask());
        ui::SelfMaskEditor* editor = window.selfMaskEditor();
        ui::ImageView* right = window.rightView();
        QTRY_VERIFY_WITH_TIMEOUT(right->isVisible() && !right->image().isNull(), 5000);
        const QImage before = right->image().convertToFormat(QImage::Format_RGB32);
        // A clicked widget position comes back as the image point it shows (the view scales the image).
        const double pxPerWidget = 320.0 / right->width();
        const QPointF corners[] = {{10, 200}, {300, 200}, {300, 235}, {10, 235}};
        for (int i = 0; i < 3; ++i) QTest::mouseClick(right, Qt::LeftButton, {}, right->widgetPointOf(corners[i]));
        QCOMPARE(editor->openPolygon(calib::CameraView::Right).size(), 3);
        // A real mouse: a press, then the double click a pixel away; the 4th point once, and the polygon closed.
        QTest::mouseClick(right, Qt::LeftButton, {}, right->widgetPointOf(corners[3]));
        QVERIFY(editor->unsaved());
        QTest::mouseDClick(right, Qt::LeftButton, {}, right->widgetPointOf(corners[3]) + QPoint(1, 0));
        QCOMPARE(editor->closedPolygons(calib::CameraView::Right).size(), std::size_t{1});
        const QPolygonF drawn = editor->closedPolygons(calib::CameraView::Right)[0];
        QCOMPARE(drawn.size(), 4);
        for (int i = 0; i < 4; ++i) {
            QVERIFY2(std::abs(drawn[i].x() - corners[i].x()) <= std::max(1.0, pxPerWidget), qPrintable(QString::number(drawn[i].x())));
            QVERIFY2(std::abs(drawn[i].y() - corners[i].y()) <= std::max(1.0, pxPerWidget), qPrintable(QString::number(drawn[i].y())));
        }
        QVERIFY(editor->openPolygon(calib::CameraView::Right).isEmpty());
        // Drawn over the view: inside the polygon the picture changes, above it not.
        QTRY_VERIFY_WITH_TIMEOUT(right->image().convertToFormat(QImage::Format_RGB32).pixel(150, 220) != before.pixel(150, 220), 5000);
        QCOMPARE(right->image().convertToFormat(QImage::Format_RGB32).pixel(150, 100), before.pixel(150, 100));
        // Two points do not make a polygon: Enter keeps them open and says why; Esc drops them. A press just outside
        // the picture lands on its edge (a mask reaches the border).
        ui::ImageView* left = window.leftView();
        QTest::mouseClick(left, Qt::LeftButton, {}, left->widgetPointOf({0, 5}) - QPoint(5, 0));
        QCOMPARE(editor->openPolygon(calib::CameraView::Left).size(), 1);
        QVERIFY2(editor->openPolygon(calib::CameraView::Left)[0].x() < 1.0, qPrintable(QString::number(editor->openPolygon(calib::CameraView::Left)[0].x())));
        QTest::keyClick(left, Qt::Key_Backspace);
        QTest::mouseClick(left, Qt::LeftButton, {}, left->widgetPointOf({5, 5}));
        QTest::mouseClick(left, Qt::LeftButton, {}, left->widgetPointOf({50, 5}));
        QTest::keyClick(left, Qt::Key_Return);
        QVERIFY(editor->closedPolygons(calib::CameraView::Left).empty());
        QVERIFY(editor->findChild<QLabel*>("note")->text().contains("at least 3"));
        QTest::keyClick(left, Qt::Key_Backspace);
        QCOMPARE(editor->openPolygon(calib::CameraView::Left).size(), 1);
        QTest::keyClick(left, Qt::Key_Escape);
        QVERIFY(editor->openPolygon(calib::CameraView::Left).isEmpty());
        // A file that cannot be written is an error; an existing file that is not a mask (a calibration chosen by
        // mistake) is not replaced.
        const QString unwritable = QString(PARALLAX_UI_TEST_TMP) + "/no-such-folder/mask.yaml";
        QVERIFY(!editor->save(unwritable).isOk());
        QVERIFY(!QFileInfo::exists(unwritable));
        const QString calibration = QString(PARALLAX_UI_TEST_TMP) + "/a-calibration.yaml";
        const std::string calibrationText = "%YAML:1.0\nfocal_px: 280\nbaseline_m: 0.12\n";
        std::ofstream(calibration.toStdString()) << calibrationText;
        const Status refused = editor->save(calibration);
        QVERIFY(!refused.isOk());
        QVERIFY2(refused.message().find("not a self mask file") != std::string::npos, refused.message().c_str());
        std::ifstream kept(calibration.toStdString());
        QCOMPARE(std::string(std::istreambuf_iterator<char>(kept), {}), calibrationText);
        // Saved in raw px with the size it was drawn for, and applied by reopening the source on the same frame.
        const QString path = QString(PARALLAX_UI_TEST_TMP) + "/drawn-mask.yaml";
        QFile::remove(path);
        QVERIFY(editor->save(path).isOk());
        auto saved = calib::loadSelfMask(path.toStdString());
        QVERIFY2(saved.isOk(), saved.isOk() ? "" : saved.error().c_str());
        QCOMPARE(saved->drawnFor, cv::Size(320, 240));
        QVERIFY(saved->left.empty());
        QCOMPARE(saved->right.size(), std::size_t{1});
        QVERIFY(window.applySelfMaskFile(path));
        QVERIFY(QString::fromStdString(engine.sourceUri()).endsWith("?self_mask=" + path));
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult() && !window.currentResult()->selfMaskRight.empty(), 10000);
        QCOMPARE(window.currentResult()->index, std::int64_t{1});
        const cv::Mat expected = calib::rasterise(saved->right, {320, 240});
        QCOMPARE(cv::countNonZero(window.currentResult()->selfMaskRight != expected), 0);
        QVERIFY(cv::countNonZero(expected) > 280 * 30);
        // The same cameras: the drawing goes on, saved; the next save suggests that file.
        QCOMPARE(editor->closedPolygons(calib::CameraView::Right).size(), std::size_t{1});
        QVERIFY(!editor->unsaved());
        QVERIFY(editor->drawsFor(engine.runner()->calibration()));
        QVERIFY(window.messageLog()->entries().join("\n").contains("in force, disparities that see the vehicle are dropped"));
    }

    void aSelfMaskDrawnOnADistortedCameraCoversWhatWasDrawn() {
        // EuRoC's cam1 (../shared/data; skipped when absent): radial distortion bends a straight rectified edge in the
        // raw image, so the saved raw polygon must follow it. Drawn on the rectified right view, saved, applied: the
        // rectified mask the pipeline drops must be the polygon drawn.
        const std::string mav = std::string(PARALLAX_SHARED_DATA) + "/euroc_mav/V1_01_easy_frames065-094/mav0";
        if (!std::filesystem::exists(mav + "/cam1/sensor.yaml")) QSKIP("shared data euroc_mav not found beside the checkout (../shared/data)");
        const std::string uri = "seq:" + mav + "/cam0/data/*.png," + mav + "/cam1/data/*.png";
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        QVERIFY(window.openSource(QString::fromStdString(uri), QString::fromStdString(mav + "/cam0/sensor.yaml," + mav + "/cam1/sensor.yaml")));
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        window.showFramePaused(3);
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult() && window.currentResult()->index == 3, 30000);
        QVERIFY(window.startDrawingSelfMask());
        ui::SelfMaskEditor* editor = window.selfMaskEditor();
        // A wide band along the bottom, where cam1 sees the airframe: its long edges bend most in the raw image.
        const QPointF drawn[] = {{20, 380}, {730, 330}, {730, 470}, {20, 470}};
        for (const QPointF& p : drawn) editor->addPoint(calib::CameraView::Right, p);
        QVERIFY(editor->closePolygon(calib::CameraView::Right));
        QTest::qWait(200);
        QVERIFY(window.grab().toImage().save(QString(PARALLAX_UI_TEST_TMP) + "/self_mask_drawing.png"));
        // Another crop moves the views; the drawing moves with them and stays on the same raw pixels.
        const cv::Mat rawBefore = calib::rasterise(editor->mask().right, {752, 480});
        const QPolygonF before = editor->closedPolygons(calib::CameraView::Right)[0];
        config::PipelineConfig wider = engine.config();
        wider.rectify.alpha = 0.6;
        QVERIFY(window.applyChange(wider, "rectify.alpha"));
        QTRY_VERIFY_WITH_TIMEOUT(editor->closedPolygons(calib::CameraView::Right)[0] != before, 10000);
        const cv::Mat rawAfter = calib::rasterise(editor->mask().right, {752, 480});
        QVERIFY2(cv::countNonZero(rawBefore != rawAfter) < 0.01 * cv::countNonZero(rawBefore),
                 qPrintable(QString("%1 raw pixels differ").arg(cv::countNonZero(rawBefore != rawAfter))));
        config::PipelineConfig cropped = wider;
        cropped.rectify.alpha = 0.0;
        QVERIFY(window.applyChange(cropped, "rectify.alpha"));
        QTRY_VERIFY_WITH_TIMEOUT(QLineF(editor->closedPolygons(calib::CameraView::Right)[0][0], before[0]).length() < 0.05, 10000);
        const QString path = QString(PARALLAX_UI_TEST_TMP) + "/euroc-drawn-mask.yaml";
        QVERIFY(editor->save(path).isOk());
        QVERIFY(window.applySelfMaskFile(path));
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult() && !window.currentResult()->selfMaskRight.empty(), 30000);
        std::vector<calib::Polygon> rectified{{}};
        for (const QPointF& p : drawn) rectified[0].emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
        const cv::Mat want = calib::rasterise(rectified, {752, 480});
        const cv::Mat got = window.currentResult()->selfMaskRight;
        const double overlap = cv::countNonZero(want & got), joined = cv::countNonZero(want | got);
        QVERIFY2(overlap / joined > 0.98, qPrintable(QString("IoU %1").arg(overlap / joined)));
        QTest::qWait(200);
        QVERIFY(window.grab().toImage().save(QString(PARALLAX_UI_TEST_TMP) + "/self_mask_applied.png"));
    }

    void openedSourcesBecomeRecentAndAMissingCameraIsAnError() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        const QString clip = QString::fromStdString("sample:" + m_dir);
        QVERIFY(window.openSource(clip));
        QCOMPARE(ui::RecentSources::list().value(0), clip);
        QVERIFY(!window.openSource("v4l2:/dev/video99"));
        QVERIFY2(window.statusBar()->currentMessage().contains("/dev/video99"), qPrintable(window.statusBar()->currentMessage()));
        QCOMPARE(ui::RecentSources::list().value(0), clip);  // a failed open is not remembered
        QCOMPARE(QString::fromStdString(engine.sourceUri()), clip);
        const std::int64_t before = window.framesShown();
        window.show();
        QTRY_VERIFY_WITH_TIMEOUT(window.framesShown() > before, 10000);  // the clip keeps playing
    }

    void recordTheStreamThenReviewTheRecording() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        openAndShow(window);
        if (QTest::currentTestFailed()) return;
        const QString dir = QString(PARALLAX_UI_TEST_TMP) + "/recording";
        std::filesystem::remove_all(dir.toStdString());
        QVERIFY(window.startRecording(dir));
        QVERIFY(!window.startRecording(dir + "2"));  // one recording at a time
        QTRY_VERIFY_WITH_TIMEOUT(engine.runner()->framesRecorded() >= 3, 10000);
        QVERIFY(window.stopRecording());
        QVERIFY(QFileInfo::exists(dir + "/clip.json"));
        QVERIFY(QFileInfo::exists(dir + "/left/000002.png"));
        // The recording opens as a source and plays.
        QVERIFY(window.openSource("sample:" + dir));
        const std::int64_t before = window.framesShown();
        QTRY_VERIFY_WITH_TIMEOUT(window.framesShown() > before, 10000);
        QVERIFY(engine.runner()->sourceInfo().frameCount >= 3);
    }

    void exportFramesSnapshotsAndBundleComparison() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        openAndShow(window);
        if (QTest::currentTestFailed()) return;
        const QString out = QString(PARALLAX_UI_TEST_TMP) + "/frames";
        std::filesystem::remove_all(out.toStdString());
        QSignalSpy finished(&window, &ui::MainWindow::frameExportFinished);
        QVERIFY(window.startFrameExport(out, 1, 2, true));
        QVERIFY(finished.wait(20000));
        QVERIFY2(finished.at(0).at(0).toBool(), qPrintable(finished.at(0).at(1).toString()));
        std::ifstream jsonl((out + "/obstacles.jsonl").toStdString());
        int lines = 0;
        for (std::string l; std::getline(jsonl, l);) ++lines;
        QCOMPARE(lines, 2);
        QVERIFY(QFileInfo::exists(out + "/000002_threshold.png"));
        QVERIFY(!QFileInfo::exists(out + "/000003_left.png"));
        // Snapshots of a 2D view and of the OpenGL 3D view.
        QVERIFY(window.saveSnapshot("view.disparity", out + "/disparity.png"));
        QVERIFY(!QImage(out + "/disparity.png").isNull());
        QVERIFY(window.raiseView("3d"));
        // A mistyped view is refused with the names that exist (parallax --view prints it on stderr).
        QVERIFY(!window.raiseView("3D view"));
        QVERIFY(window.messageLog()->lastMessage().startsWith("no view named 3D view (views: 3d, classes,"));
        // Every name it lists is one raiseView takes.
        const QString listed = window.messageLog()->lastMessage().section("(views: ", 1).chopped(1);
        for (const QString& name : listed.split(", ")) QVERIFY2(window.raiseView(name), qPrintable(name));
        QVERIFY(window.raiseView("3d"));
        QVERIFY(window.saveSnapshot("view.3d", out + "/3d.png"));
        QVERIFY(!window.saveSnapshot("view.nonexistent", out + "/x.png"));
        // A bundle re-imported: equal at first, then the one changed key, and applying it restores the value.
        const QString bundle = QString(PARALLAX_UI_TEST_TMP) + "/compare-bundle";
        QVERIFY(window.exportBundle(bundle));
        auto same = window.compareWithBundle(bundle);
        QVERIFY(same.isOk());
        QVERIFY2(same->isEmpty(), qPrintable(same->join("; ")));
        config::PipelineConfig changed = engine.config();
        changed.sad.window = 11;
        QVERIFY(window.applyChange(changed, "test"));
        auto diff = window.compareWithBundle(bundle);
        QVERIFY(diff.isOk());
        QCOMPARE(diff->size(), 1);
        QVERIFY(diff->front().startsWith("sad.window: 11 here"));
        QVERIFY(window.applyBundle(bundle));
        QCOMPARE(engine.config().sad.window, config::PipelineConfig{}.sad.window);
        QVERIFY(!window.compareWithBundle(QString(PARALLAX_UI_TEST_TMP) + "/no-bundle").isOk());
    }

    void sourceFailingMidStreamIsShownAndTheAppStaysUsable() {
        // Frame 2 of the left view is cut short: the error appears, the window keeps working, another source opens.
        const std::string broken = std::string(PARALLAX_UI_TEST_TMP) + "/broken";
        std::filesystem::remove_all(broken);
        std::filesystem::create_directories(broken);
        std::filesystem::copy(m_dir + "/left", broken + "/left", std::filesystem::copy_options::recursive);
        std::filesystem::copy(m_dir + "/right", broken + "/right", std::filesystem::copy_options::recursive);
        std::filesystem::resize_file(broken + "/left/000002.png", 64);
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        window.show();
        QVERIFY(window.openSource(QString::fromStdString("seq:" + broken + "/left," + broken + "/right?calibration=" + m_dir + "/calibration.yaml")));
        QTRY_VERIFY_WITH_TIMEOUT(window.statusBar()->currentMessage().contains("000002.png"), 10000);
        QVERIFY(window.openSource(QString::fromStdString("sample:" + m_dir)));
        const std::int64_t before = window.framesShown();
        QTRY_VERIFY_WITH_TIMEOUT(window.framesShown() > before + 1, 10000);
    }

    void timelineMarksEventsAndJumpsBetweenMarks() {
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        QVERIFY(window.openSource(QString::fromStdString("sample:" + m_dir)));
        window.show();
        ui::Timeline* t = window.timeline();
        QVERIFY(t->isEnabled());
        // Right under the seek slider and over its span: the mark of the frame the slider shows lies under the
        // handle's centre (it sat 270 px to the left of it on a 1300 px window, the two strips of different widths).
        QSlider* slider = window.frameSlider();
        QTRY_VERIFY_WITH_TIMEOUT(slider->maximum() == 3, 10000);
        QCOMPARE(t->mapTo(&window, QPoint(0, 0)).x(), slider->mapTo(&window, QPoint(0, 0)).x());
        QCOMPARE(t->width(), slider->width());
        const int handle = slider->style()->pixelMetric(QStyle::PM_SliderLength, nullptr, slider);
        for (int v = 0; v <= 3; ++v) {
            const int centre = QStyle::sliderPositionFromValue(0, 3, v, slider->width() - handle) + handle / 2;
            QVERIFY2(std::abs(t->xOf(v) - centre) <= 1.5,
                     qPrintable(QString("frame %1: mark at %2, handle at %3").arg(v).arg(t->xOf(v)).arg(centre)));
        }
        // Visit every frame of the 4-frame clip; the last ones carry the obstacle ahead within the look-ahead
        // only when the clip comes that close, so the marks must equal exactly the frames that reported obstacles.
        std::set<qint64> withObstacles;
        for (qint64 f = 0; f < 4; ++f) {
            window.showFramePaused(f);
            QTRY_VERIFY_WITH_TIMEOUT(window.currentResult() && window.currentResult()->index == f, 10000);
            if (!window.currentResult()->obstacles.empty()) withObstacles.insert(f);
        }
        QCOMPARE(t->events(), withObstacles);
        t->toggleBookmark(1);
        t->toggleBookmark(3);
        window.showFramePaused(0);
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult()->index == 0, 10000);
        t->setCurrent(0);
        const qint64 next = t->nextMark(+1);
        QVERIFY(next == 1 || (withObstacles.count(next) && next < 1));
        t->setCurrent(3);
        QCOMPARE(t->nextMark(+1), qint64(-1));
        QVERIFY(t->nextMark(-1) >= 1);
        t->toggleBookmark(3);
        QCOMPARE(t->bookmarks(), std::set<qint64>({1}));
    }

    void flightLinkShowsWhatFlyWouldSendAndATlog() {
        // The Flight link view decodes the bytes of the same output `fly` uses: on a paused frame with the sector
        // filter off, the sectors it shows are the result's, saturated as sent; then a .tlog written by that output
        // is shown record by record, and a file that is not one is refused with the view unchanged.
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        config::PipelineConfig cfg = engine.config();
        cfg.mavlink.sectorHoldFrames = 0;
        QVERIFY(window.applyChange(cfg, "hold off"));
        openAndShow(window, 2);
        if (QTest::currentTestFailed()) return;
        QVERIFY(window.raiseView("flightlink"));
        const auto r = window.currentResult();
        QVERIFY(r && r->regions);
        const ui::FlightLinkView* view = window.flightLinkView();
        QTRY_VERIFY_WITH_TIMEOUT(view->monitor().sectors().has_value(), 5000);
        auto expected = flight::obstacleDistanceMessage(r->regions->sectorsCm, r->regions->maxDistanceCm, engine.config(), 0);
        QTRY_VERIFY_WITH_TIMEOUT(view->monitor().sectors()->distancesCm == expected.distancesCm, 5000);
        QCOMPARE(view->monitor().badCrc(), 0u);
        const QString shot = QString(PARALLAX_UI_TEST_TMP) + "/flight_link.png";
        QVERIFY(window.saveSnapshot("view.flightlink", shot));

        const std::string tlog = std::string(PARALLAX_UI_TEST_TMP) + "/flight.tlog";
        {
            flight::MavlinkOutput out(engine.config(), flight::MavlinkOutput::TimeBase::FrameTimes);
            QVERIFY(out.openRecording(tlog).isOk());
            for (int i = 0; i < 3; ++i) {
                pipeline::FrameResult f = *r;
                f.index = i;
                f.timestampS = 0.1 * i;
                QVERIFY(out.publish(f));
            }
        }
        QVERIFY(window.openMavlinkRecording(QString::fromStdString(tlog)));
        QVERIFY(view->showingTlog());
        const auto rates = view->monitor().rates();
        auto od = std::find_if(rates.begin(), rates.end(), [](const auto& x) { return x.name == "OBSTACLE_DISTANCE"; });
        QVERIFY(od != rates.end());
        QCOMPARE(od->count, 3u);
        const std::string junk = std::string(PARALLAX_UI_TEST_TMP) + "/junk.tlog";
        std::ofstream(junk) << "not a tlog";
        QVERIFY(!window.openMavlinkRecording(QString::fromStdString(junk)));
        QVERIFY(view->showingTlog());  // the recording shown before stays
        const auto ratesAfter = view->monitor().rates();
        QCOMPARE(std::find_if(ratesAfter.begin(), ratesAfter.end(), [](const auto& x) { return x.name == "OBSTACLE_DISTANCE"; })->count, 3u);
    }

    void tuneDockSearchesTheOpenClipAndAppliesTheBestAsOneUndoStep() {
        // The Tune dock runs the tuner off the GUI thread over the open clip: a trial per budget step (plus the config
        // in force), each shown in the plot, the report written; Apply best is one undo step and undo restores the key.
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        config::PipelineConfig poor = engine.config();
        poor.refine.uniqueness = 95;  // rejects most disparities: the search can only do better
        QVERIFY(window.applyChange(poor, "poor uniqueness"));
        openAndShow(window);
        if (QTest::currentTestFailed()) return;
        ui::TunePanel* tune = window.tunePanel();
        QVERIFY(tune);
        tune->setKeys({});
        QVERIFY(!tune->start());  // nothing chosen: refused with the reason shown
        tune->setKeys({"refine.uniqueness"});
        QCOMPARE(tune->keys(), QStringList{"refine.uniqueness"});
        tune->setObjective(tune::Objective::Unsupervised);
        tune->setBudget(3);
        const QString out = QString(PARALLAX_UI_TEST_TMP) + "/tune";
        QDir(out).removeRecursively();
        tune->setOutDir(out);
        QSignalSpy finished(tune, &ui::TunePanel::finished);
        QVERIFY(tune->start());
        QVERIFY(tune->running());
        QVERIFY(!tune->start());  // one search at a time
        QVERIFY(finished.wait(90000));
        QVERIFY2(finished.at(0).at(0).toBool(), qPrintable(finished.at(0).at(1).toString()));
        QCOMPARE(tune->trials().size(), std::size_t{4});
        QCOMPARE(tune->plot()->objectives().size(), std::size_t{4});
        for (const char* f : {"trials.csv", "best.yaml", "report.md", "score_by_trial.png"}) QVERIFY2(QFileInfo::exists(out + "/" + f), f);
        const auto best = tune->bestConfig();
        QVERIFY(best);
        QVERIFY(best->refine.uniqueness < 95);
        const auto& bestTrial = tune->trials()[static_cast<std::size_t>(tune::bestTrial(tune->trials()))];
        QCOMPARE(std::to_string(best->refine.uniqueness), bestTrial.values.at(0));  // the best trial's value
        QCOMPARE(config::Registry::instance().differences(engine.config(), *best), std::vector<std::string>{"refine.uniqueness"});
        const int steps = window.undoStack()->count();
        QVERIFY(tune->applyBest());
        QCOMPARE(window.undoStack()->count(), steps + 1);
        QCOMPARE(engine.config().refine.uniqueness, best->refine.uniqueness);
        window.undoStack()->undo();
        QCOMPARE(engine.config().refine.uniqueness, 95);
        QVERIFY(window.saveSnapshot("panel.tune", QString(PARALLAX_UI_TEST_TMP) + "/tune_dock.png"));
        // Stop: a long search ends within a frame, and the trial it cut short is not recorded
        tune->setBudget(200);
        tune->setOutDir(out + "_stopped");
        QSignalSpy stopped(tune, &ui::TunePanel::finished);
        QVERIFY(tune->start());
        tune->stop();
        QVERIFY(stopped.wait(60000));
        QVERIFY(!tune->running());
        QVERIFY2(tune->trials().size() <= 1, qPrintable(QString::number(tune->trials().size())));
        QVERIFY2(stopped.at(0).at(1).toString().contains("Stopped"), qPrintable(stopped.at(0).at(1).toString()));
        QVERIFY(window.raiseView("panel.tune"));
        QTest::qWait(200);
        QVERIFY(window.grab().toImage().save(QString(PARALLAX_UI_TEST_TMP) + "/tune_window.png"));
    }

    void abCompareShowsBothConfigsOnTheSameFrameAndTheirScores() {
        // A/B compare: B = the config before the last change (another census window); the paused frame processed under
        // both, their disparity difference drawn, the differing key named; a broken B file leaves B as it was; both
        // scored on the clip.
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        openAndShow(window, 2);
        if (QTest::currentTestFailed()) return;
        ui::CompareView* compare = window.compareView();
        QVERIFY(compare);
        QVERIFY(!compare->compareFrame(2));  // no B yet: refused with the reason
        QVERIFY(!window.configBeforeLastChange());
        config::PipelineConfig a = engine.config();
        a.census.window = a.census.window == 11 ? 5 : 11;
        QVERIFY(window.applyChange(a, "census window"));
        const auto before = window.configBeforeLastChange();
        QVERIFY(before);
        QVERIFY(before->census.window != a.census.window);
        compare->setConfigB(*before, "before the last change");
        QSignalSpy compared(compare, &ui::CompareView::compared);
        QVERIFY(compare->compareFrame(2));
        QVERIFY(compared.wait(60000));
        QVERIFY2(compared.at(0).at(0).toBool(), qPrintable(compared.at(0).at(1).toString()));
        QVERIFY(compare->resultA() && compare->resultB());
        QCOMPARE(compare->resultA()->index, qint64{2});
        QCOMPARE(compare->resultB()->index, qint64{2});
        const QImage diff = compare->differenceImage();
        QCOMPARE(diff.size(), QSize(compare->resultA()->disparity.disparity16.cols, compare->resultA()->disparity.disparity16.rows));
        int differing = 0;
        for (int y = 0; y < diff.height(); y += 2)
            for (int x = 0; x < diff.width(); x += 2) differing += qRed(diff.pixel(x, y)) > 60 || qBlue(diff.pixel(x, y)) > 200;
        QVERIFY2(differing > 0, "another census window must change some disparities");
        QVERIFY2(compare->summary().contains("census.window"), qPrintable(compare->summary()));
        // A is the config in force, B the one before: each equal to that frame processed on its own
        const pipeline::ClipEntry clip{"sample:" + m_dir, 1.0, ""};
        auto ownA = pipeline::processClipFrame(clip, 2, engine.config());
        auto ownB = pipeline::processClipFrame(clip, 2, *before);
        QVERIFY(ownA && ownB);
        QCOMPARE(cv::norm(ownA->disparity.disparity16, compare->resultA()->disparity.disparity16, cv::NORM_INF), 0.0);
        QCOMPARE(cv::norm(ownB->disparity.disparity16, compare->resultB()->disparity.disparity16, cv::NORM_INF), 0.0);
        QVERIFY(cv::norm(ownA->disparity.disparity16, ownB->disparity.disparity16, cv::NORM_INF) > 0);
        const std::string junk = std::string(PARALLAX_UI_TEST_TMP) + "/junk_b.yaml";
        std::ofstream(junk) << "census:\n  window: banana\n";
        QVERIFY(!compare->loadConfigB(QString::fromStdString(junk)));
        QCOMPARE(compare->configB()->census.window, before->census.window);  // B as it was
        QVERIFY2(compare->message().contains("banana"), qPrintable(compare->message()));
        QVERIFY(compare->summary().contains("census.window"));  // the comparison shown stays
        QSignalSpy scored(compare, &ui::CompareView::scored);
        QVERIFY(compare->scoreBoth());
        QVERIFY(scored.wait(120000));
        QVERIFY2(scored.at(0).at(0).toBool(), qPrintable(scored.at(0).at(1).toString()));
        QCOMPARE(compare->scores().size(), std::size_t{2});
        QCOMPARE(compare->scores()[0].frames, 4);
        QCOMPARE(compare->scores()[1].frames, 4);
        QVERIFY(window.raiseView("view.compare"));
        QTest::qWait(200);
        QVERIFY(window.grab().toImage().save(QString(PARALLAX_UI_TEST_TMP) + "/compare_window.png"));
    }

    void tuneAndCompareOnARealStreet() {
        // The Karlsruhe street (../shared/data; skipped with a message when absent): census against sgm on one frame,
        // both with regions and sectors; a one-trial tune over the 30 frames without ground truth.
        const std::string seq = std::string(PARALLAX_SHARED_DATA) + "/karlsruhe_sequences/2010_03_09_drive_0023_frames000-029";
        if (!std::filesystem::exists(seq + "/calib.txt")) QSKIP("shared data karlsruhe_sequences not found beside the checkout (../shared/data)");
        const std::string uri = "seq:" + seq + "/I1_*.png," + seq + "/I2_*.png";
        ui::EngineBridge engine;
        ui::MainWindow window(engine);
        QVERIFY(window.openSource(QString::fromStdString(uri), QString::fromStdString(seq + "/calib.txt")));
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        window.showFramePaused(10);
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult() && window.currentResult()->index == 10, 30000);
        ui::CompareView* compare = window.compareView();
        config::PipelineConfig sgm = engine.config();
        sgm.stereo.algorithm = stereo::Algorithm::Sgm;
        compare->setConfigB(sgm, "sgm");
        QSignalSpy compared(compare, &ui::CompareView::compared);
        QVERIFY(compare->compareFrame(10));
        QVERIFY(compared.wait(120000));
        QVERIFY2(compared.at(0).at(0).toBool(), qPrintable(compared.at(0).at(1).toString()));
        QVERIFY(compare->resultA()->regions && compare->resultB()->regions);
        QCOMPARE(compare->differenceImage().size(), QSize(1344, 372));
        QVERIFY(compare->summary().contains("stereo.algorithm"));
        QVERIFY(window.raiseView("view.compare"));
        QTest::qWait(300);
        QVERIFY(window.grab().toImage().save(QString(PARALLAX_UI_TEST_TMP) + "/compare_karlsruhe.png"));
#if defined(__SANITIZE_ADDRESS__)
        return;  // two trials over 30 wide frames with a second match each take minutes under AddressSanitizer
#endif
        ui::TunePanel* tune = window.tunePanel();
        tune->setKeys({"census.window"});
        tune->setObjective(tune::Objective::Unsupervised);
        tune->setBudget(1);
        tune->setOutDir(QString(PARALLAX_UI_TEST_TMP) + "/tune_karlsruhe");
        QDir(QString(PARALLAX_UI_TEST_TMP) + "/tune_karlsruhe").removeRecursively();
        QSignalSpy finished(tune, &ui::TunePanel::finished);
        QVERIFY(tune->start());
        QVERIFY(finished.wait(180000));
        QVERIFY2(finished.at(0).at(0).toBool(), qPrintable(finished.at(0).at(1).toString()));
        QCOMPARE(tune->trials().size(), std::size_t{2});
        for (const auto& t : tune->trials()) QVERIFY2(std::isfinite(t.objective), t.statusText().c_str());  // scored without ground truth
    }

private:
    /// Share of pixels that differ clearly from the 3D view's background (0.09, 0.09, 0.11).
    static double drawnFraction(const QImage& image) {
        std::int64_t drawn = 0;
        for (int y = 0; y < image.height(); ++y)
            for (int x = 0; x < image.width(); ++x) {
                const QColor c = image.pixelColor(x, y);
                if (std::abs(c.red() - 23) + std::abs(c.green() - 23) + std::abs(c.blue() - 28) > 24) ++drawn;
            }
        return static_cast<double>(drawn) / std::max<std::int64_t>(1, std::int64_t(image.width()) * image.height());
    }

    /// Opens the test clip, shows the window and waits for two results; with pausedAt >= 0 then pauses on
    /// that frame and waits until it is shown (QVERIFY inside: callers check QTest::currentTestFailed()).
    void openAndShow(ui::MainWindow& window, qint64 pausedAt = -1) {
        QVERIFY(window.openSource(QString::fromStdString("sample:" + m_dir)));
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QTRY_VERIFY_WITH_TIMEOUT(window.framesShown() >= 2, 10000);
        if (pausedAt < 0) return;
        window.showFramePaused(pausedAt);
        QTRY_VERIFY_WITH_TIMEOUT(window.currentResult() && window.currentResult()->index == pausedAt, 10000);
    }

    std::string m_dir;
    int m_savedLeftWidth = 0;
};

int main(int argc, char** argv) {
#if defined(__SANITIZE_ADDRESS__)
    // Mesa's software GL driver is unloaded when the last window closes; LeakSanitizer then finds the ICU
    // caches its LLVM held unreachable (the driver's globals are gone) and cannot even name the library.
    // Kept loaded, they stay reachable: what LSan reports is ours.
    (void)dlopen(PARALLAX_DRI_DIR "/swrast_dri.so", RTLD_NOW | RTLD_NODELETE);
#endif
    ui::prepareOpenGL();
    QStandardPaths::setTestModeEnabled(true);  // recent sources go to a test settings file
    QApplication app(argc, argv);
    QApplication::setOrganizationName("parallax-tests");
    MainWindowTest t;
    return QTest::qExec(&t, argc, argv);
}

#include "test_main_window.moc"
