// GUI tests under Xvfb: the window opens a clip, shows engine results, survives bad input.
#include <QApplication>
#include <QStatusBar>
#include <QtTest/QtTest>
#include <filesystem>
#include <fstream>

#include "main_window/main_window.hpp"
#include "sim/clip.hpp"
#include "views2d/image_view.hpp"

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
        QVERIFY(window.openSource(QString::fromStdString("sample:" + m_dir)));
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QTRY_VERIFY_WITH_TIMEOUT(window.framesShown() >= 2, 10000);
        const QImage disparity = window.disparityView()->image();
        QVERIFY(!disparity.isNull());
        QCOMPARE(disparity.size(), QSize(320, 240));
        // Not blank: the disparity picture has many distinct colours.
        QSet<QRgb> colours;
        for (int y = 0; y < disparity.height(); y += 4)
            for (int x = 0; x < disparity.width(); x += 4) colours.insert(disparity.pixel(x, y));
        QVERIFY2(colours.size() > 20, qPrintable(QString("only %1 colours").arg(colours.size())));
        const QImage shot = window.grab().toImage();
        QVERIFY(shot.save(QString(PARALLAX_UI_TEST_TMP) + "/main_window.png"));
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
        QCOMPARE(engine.config().stereo.numDisparities, config::PipelineConfig{}.stereo.numDisparities);
        const std::int64_t before = window.framesShown();
        QTRY_VERIFY_WITH_TIMEOUT(window.framesShown() > before, 10000);  // still running
    }

private:
    std::string m_dir;
};

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    MainWindowTest t;
    return QTest::qExec(&t, argc, argv);
}

#include "test_main_window.moc"
