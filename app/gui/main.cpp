// parallax: the desktop tuning and review application. Set-up only; everything lives in ui/.
#include <QApplication>
#include <QCommandLineParser>
#include <QScreen>
#include <QSettings>
#include <iostream>

#include "base/allocator.hpp"
#include "base/log.hpp"
#include "main_window/main_window.hpp"
#include "main_window/message_log.hpp"
#include "views3d/scene_view.hpp"

int main(int argc, char** argv) {
    parallax::keepFrameBuffersInHeap();
    parallax::ui::prepareOpenGL();  // before the QApplication: the 3D view's GL context
    // A 4K screen at 192 dpi gets twice the pixels per point, so text and controls keep their size.
    QApplication::setAttribute(Qt::AA_EnableHighDpiScaling);
    QApplication::setAttribute(Qt::AA_UseHighDpiPixmaps);
    QApplication app(argc, argv);
    QApplication::setOrganizationName("parallax");  // settings (recent sources) under ~/.config/parallax
    QApplication::setApplicationName("parallax");
    QApplication::setApplicationVersion(PARALLAX_VERSION);
    QCommandLineParser parser;
    parser.setApplicationDescription("Parallax: tune and review stereo obstacle detection");
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument("source", "Source URI to open (default: sample:, the bundled synthetic clip)");
    QCommandLineOption configOption("config", "YAML config to load", "file");
    parser.addOption(configOption);
    QCommandLineOption calibrationOption("calibration", "Calibration file (wins over the source's own; as parallax-cli run --calibration)",
                                         "file");
    parser.addOption(calibrationOption);
    QCommandLineOption selfMaskOption("self-mask", "YAML of polygons where the vehicle's own parts are in view (as parallax-cli run --self-mask)",
                                      "file");
    parser.addOption(selfMaskOption);
    QCommandLineOption frameOption("frame", "Open paused at this frame (seekable sources)", "index");
    parser.addOption(frameOption);
    QCommandLineOption viewOption("view", "Bring these views to the front (comma-separated dock names: 3d, topdown, classes, vdisparity, "
                                          "udisparity, threshold, performance, flightlink, ...)", "names");
    parser.addOption(viewOption);
    QCommandLineOption tlogOption("tlog", "Show this MAVLink recording (.tlog) in the Flight link view", "file");
    parser.addOption(tlogOption);
    parser.process(app);

    parallax::log::setSink([](parallax::log::Level level, const std::string& m) {
        if (level != parallax::log::Level::Debug) std::cerr << parallax::log::levelName(level) << ": " << m << "\n";
    });
    parallax::ui::EngineBridge engine;
    parallax::ui::MainWindow window(engine);
    window.setRememberLayout(true);
    window.restoreLayout(QSettings());  // the docks where they were when the app was last closed
    // A refused config or view is reported on stderr too, whole, and the Messages dock comes to the front: the window
    // opening with the defaults must not look as if the file had been applied.
    const auto lastMessage = [&] { return window.messageLog()->lastMessage().toStdString(); };
    if (parser.isSet(configOption) && !window.loadConfig(parser.value(configOption))) {
        std::cerr << lastMessage() << "\n";  // its lines name the file, line and column
        window.raiseView("messages");
    }
    const QString source = parser.positionalArguments().value(0, "sample:");
    if (!window.openSource(source, parser.value(calibrationOption), parser.value(selfMaskOption))) {
        // The reason is in the Messages dock: bring it to the front, so an empty window does not stand there unexplained.
        std::cerr << "cannot open " << source.toStdString() << ": " << lastMessage() << "\n";
        window.raiseView("messages");
    }
    if (parser.isSet(frameOption)) {
        bool isIndex = false;
        const qint64 frame = parser.value(frameOption).toLongLong(&isIndex);
        if (!isIndex) {
            std::cerr << "--frame: '" << parser.value(frameOption).toStdString() << "' is not a frame index\n";
        } else if (!window.showFramePaused(frame)) {
            std::cerr << "--frame: " << lastMessage() << "\n";
        }
    }
    if (parser.isSet(viewOption))
        for (const QString& name : parser.value(viewOption).split(',', Qt::SkipEmptyParts))
            if (!window.raiseView(name.trimmed())) {
                std::cerr << "--view: " << lastMessage() << "\n";
                window.raiseView("messages");
            }
    if (parser.isSet(tlogOption) && !window.openMavlinkRecording(parser.value(tlogOption)))
        std::cerr << "cannot show " << parser.value(tlogOption).toStdString() << "\n";
    // A small screen: maximized, so the title bar does not push the window past the screen's edge.
    const QSize screen = window.screen() ? window.screen()->availableGeometry().size() : QSize(1920, 1080);
    if (screen.width() < 1600 || screen.height() < 1000) window.showMaximized();
    else window.show();
    return QApplication::exec();
}
