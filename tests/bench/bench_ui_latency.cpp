// GUI latency benchmark (not a test): on a paused 640x480 frame, move a parameter's slider (by default the
// matcher's window) and time until the recomputed result is drawn in every view. Run under a virtual display:
//   xvfb-run -a build/release/bin/bench_ui_latency [repetitions] [matcher] [3d|2d] [key]
// key: any registry key with a slider, moved between two neighbouring positions (e.g. guided.epsilon, a Live
// filter key, against census.window, a matcher key).
// Prints median, p95 and max in ms; docs/benchmarks.md records the numbers.
#include <QApplication>
#include <QElapsedTimer>
#include <QSlider>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include "base/allocator.hpp"
#include "main_window/main_window.hpp"
#include "params/parameter_panel.hpp"
#include "sim/clip.hpp"
#include "views3d/scene_view.hpp"

using namespace parallax;

int main(int argc, char** argv) {
    keepFrameBuffersInHeap();
    ui::prepareOpenGL();
    QApplication app(argc, argv);
    const int repetitions = argc > 1 ? std::atoi(argv[1]) : 40;
    const std::string matcher = argc > 2 ? argv[2] : "sad";
    const bool front3d = !(argc > 3 && std::string(argv[3]) == "2d");  // "2d": the 3D view stays behind its tab
    const std::string key = argc > 4 ? argv[4] : (matcher == "census" ? "census.window" : "sad.window");

    const std::string dir = (std::filesystem::temp_directory_path() / "parallax-bench-ui-640").string();
    sim::SceneSpec spec;
    spec.width = 640;
    spec.height = 480;
    spec.focalPx = 560;
    spec.frames = 8;
    if (!sim::clipIsCurrent(spec, dir))
        if (Status s = sim::writeClip(spec, dir); !s) {
            std::fprintf(stderr, "%s\n", s.message().c_str());
            return 1;
        }
    ui::EngineBridge engine;
    ui::MainWindow window(engine);
    config::PipelineConfig cfg;
    if (auto set = config::Registry::instance().setFromText(cfg, "stereo.algorithm=" + matcher); !set) {
        std::fprintf(stderr, "%s\n", set.error().c_str());
        return 2;
    }
    cfg.stereo.numDisparities = 128;
    if (!window.applyChange(cfg, "bench") || !window.openSource(QString::fromStdString("sample:" + dir))) return 1;
    window.show();
    if (front3d) window.raiseView("3d");  // the costliest view to redraw in front (software OpenGL here)
    window.showFramePaused(4);
    auto waitFor = [&](auto&& done) {
        QElapsedTimer t;
        t.start();
        while (!done() && t.elapsed() < 10000) QApplication::processEvents(QEventLoop::AllEvents, 1);
        return done();
    };
    if (!waitFor([&] { return window.currentResult() && window.currentResult()->index == 4; })) return 1;

    ui::ParameterRow* target = window.parameterPanel()->row(key);
    if (!target || !target->slider()) {
        std::fprintf(stderr, "%s: no such key with a slider\n", key.c_str());
        return 2;
    }
    // Two neighbouring slider positions near the middle of the key's range.
    const int middle = (target->slider()->minimum() + target->slider()->maximum()) / 2;
    std::vector<double> ms, applyMs, processMs, paintMs;
    std::map<std::string, std::vector<double>> stageMs;
    for (int i = 0; i < repetitions; ++i) {
        const int next = target->slider()->value() == middle ? middle + target->slider()->singleStep() : middle;
        const auto before = window.currentResult()->configGeneration;
        QElapsedTimer t;
        t.start();
        target->slider()->setValue(next);
        applyMs.push_back(t.nsecsElapsed() / 1e6);  // the config reached the engine (matchers built)
        if (!waitFor([&] { return window.currentResult()->configGeneration != before; })) {
            std::fprintf(stderr, "no recomputed result after 10 s\n");
            return 1;
        }
        const double shownAt = t.nsecsElapsed() / 1e6;  // showResult has converted the visible views' pictures
        // The views asked for repaints (update()); the next event-loop pass paints them, as in the app.
        QApplication::sendPostedEvents();
        QApplication::processEvents();
        ms.push_back(t.nsecsElapsed() / 1e6);
        paintMs.push_back(ms.back() - shownAt);
        processMs.push_back(window.currentResult()->totalMs);
        for (const auto& stage : window.currentResult()->stageTimes) stageMs[name(stage.stage)].push_back(stage.ms);
    }
    auto report = [](const char* what, std::vector<double> v) {
        std::sort(v.begin(), v.end());
        std::printf("  %-34s median %6.1f ms, p95 %6.1f ms, max %6.1f ms\n", what, v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 95 / 100)],
                    v.back());
    };
    std::printf("paused 640x480 frame, %s, 128 disparities, %s, %d changes of %s:\n", matcher.c_str(),
                front3d ? "3D view in front" : "2D views only (3D behind a tab)", repetitions, key.c_str());
    report("slider change -> redrawn views", ms);
    report("  of which: config applied", applyMs);
    report("  of which: frame processing", processMs);
    for (auto& [name, times] : stageMs) report(("      " + name).c_str(), times);
    report("  of which: painting the window", paintMs);
    return 0;
}
