// parallax-cli bench: matcher speed over a grid of resolutions, windows and disparity ranges, all
// matchers on the same synthetic images in the same run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "base/strings.hpp"
#include "commands.hpp"
#include "config/config_io.hpp"
#include "config/registry.hpp"
#include "calib/calibration.hpp"
#include "capture/memory_source.hpp"
#include "pipeline/engine.hpp"
#include "sim/scene.hpp"
#include "stereo/local/local_kernels.hpp"
#include "stereo/matcher.hpp"

namespace parallax::cli {
namespace {

struct BenchOptions {
    std::string resolutions = "320x240,640x480,1024x768";
    std::string windows = "3,5,7,9,11,13";
    std::string ranges = "20,40,60,80,100,120,128,256";
    std::string matchers = "sad,census,sgm,bm,sgbm";
    std::string csv, markdown, config;
    std::vector<std::string> sets;
    int runs = 5;
    int threads = 0;
    std::string simd;
    bool pipeline = false;
    int frames = 60;
};

struct BenchRow {
    std::string matcher;
    int width, height, window, numDisparities, threads;
    int searched;  ///< disparities actually searched (OpenCV rounds up to a multiple of 16)
    double msMedian;
    std::string note;
};

Result<std::vector<int>> ints(const std::string& list, const char* what) {
    std::vector<int> v;
    for (const auto& s : text::split(list, ',')) {
        char* end = nullptr;
        const long x = std::strtol(s.c_str(), &end, 10);
        if (s.empty() || *end != '\0' || x <= 0) return Status::error(std::string("--") + what + ": '" + s + "' is not a positive integer");
        v.push_back(static_cast<int>(x));
    }
    return v;
}

/// The synthetic flight at another image size, with the same field of view.
sim::SceneSpec sceneAt(cv::Size size) {
    sim::SceneSpec spec;
    spec.focalPx = spec.focalPx * size.width / spec.width;
    spec.width = size.width;
    spec.height = size.height;
    return spec;
}

/// A realistic textured pair at the requested size: a frame of the synthetic flight.
std::pair<cv::Mat, cv::Mat> benchPair(int w, int h) {
    sim::SceneSpec spec = sceneAt({w, h});
    spec.baselineM = 0.3;  // wide enough that near obstacles use a large part of a 256 range
    const sim::Scene scene = sim::makeScene(spec);
    const sim::RenderedPair r = sim::renderFrame(scene, spec.frames - 1);
    cv::Mat l, rr;
    cv::cvtColor(r.left, l, cv::COLOR_BGR2GRAY);
    cv::cvtColor(r.right, rr, cv::COLOR_BGR2GRAY);
    return {l, rr};
}

/// The whole path from a rectified pair to the obstacle list, pipelined and serial, on a rendered clip.
int benchPipeline(const BenchOptions& o, const config::PipelineConfig& base, const std::vector<cv::Size>& sizes) {
    std::printf("| resolution | matcher | window | disparities | frames | pipelined frames/s | serial frames/s | match ms | filter ms | reproject ms | ground profile ms | classes+regions ms | detect ms |\n"
                "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const cv::Size size : sizes) {
        sim::SceneSpec spec = sceneAt(size);
        spec.frames = o.frames;
        const sim::Scene scene = sim::makeScene(spec);
        std::vector<StereoFrame> frames;
        for (int i = 0; i < spec.frames; ++i) {
            const sim::RenderedPair r = sim::renderFrame(scene, i);
            frames.push_back({r.left, r.right, 0.0, i});
        }
        const auto calibration = sim::calibrationOf(spec);
        double fps[2] = {0, 0};
        int searched = base.stereo.numDisparities;  // as configured: stereo.min_range_m may raise it for this camera
        std::vector<double> stage[6];
        for (int pipelined = 1; pipelined >= 0; --pipelined) {
            pipeline::Pipeline pipe;
            if (Status s = pipe.configure(base, calibration); !s) return fail(s.message());
            searched = pipe.snapshot()->numDisparities;
            std::vector<double> runs;
            for (int run = 0; run <= o.runs; ++run) {
                capture::MemorySource source(frames, spec.fps);
                const capture::SensorTracks noTracks;
                pipeline::Engine engine(pipe, source, noTracks, [&](pipeline::FrameResult&& r) {
                    if (!pipelined || run == 0) return;
                    // Columns: match, filter, reproject, ground profile (V-disparity + line), classes + regions + waypoint, detect.
                    double ms[6] = {0, 0, 0, 0, 0, 0};
                    for (const auto& st : r.stageTimes) {
                        using pipeline::Stage;
                        int k = -1;
                        switch (st.stage) {
                            case Stage::Match: k = 0; break;
                            case Stage::Filter: k = 1; break;
                            case Stage::Reproject: k = 2; break;
                            case Stage::VDisparity:
                            case Stage::RoadProfile: k = 3; break;
                            case Stage::Classify:
                            case Stage::Regions: k = 4; break;
                            case Stage::Detect: k = 5; break;
                            case Stage::Rectify:
                            case Stage::Grey: break;
                        }
                        if (k >= 0) ms[k] += st.ms;
                    }
                    for (int k = 0; k < 6; ++k) stage[k].push_back(ms[k]);
                }, {-1, pipelined == 1});
                const auto t0 = std::chrono::steady_clock::now();
                if (Status s = engine.run(); !s) return fail(s.message());
                const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                if (run > 0) runs.push_back(static_cast<double>(frames.size()) / sec);  // run 0 warms up
            }
            std::sort(runs.begin(), runs.end());
            fps[pipelined] = runs[runs.size() / 2];
        }
        auto median = [](std::vector<double>& v) {
            if (v.empty()) return 0.0;
            std::sort(v.begin(), v.end());
            return v[v.size() / 2];
        };
        const std::string matcher = param::toText(config::Registry::instance().find("stereo.algorithm")->get(base));
        const int window = base.stereo.algorithm == stereo::Algorithm::Sad   ? base.sad.window
                           : base.stereo.algorithm == stereo::Algorithm::Sgm ? base.census.window
                                                                             : base.shd.window;
        std::printf("| %dx%d | %s | %d | %d | %zu | %.1f | %.1f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |\n", size.width, size.height, matcher.c_str(),
                    window, searched, frames.size(), fps[1], fps[0], median(stage[0]), median(stage[1]), median(stage[2]),
                    median(stage[3]), median(stage[4]), median(stage[5]));
        std::fflush(stdout);
    }
    return kExitOk;
}

int benchCommand(const BenchOptions& o) {
    config::PipelineConfig defaults;
    defaults.bm.prefilterType = stereo::BmPrefilter::XSobel;  // BM's cheapest prefilter (unless a config says otherwise)
    defaults.bm.speckleWindow = 0;                            // no speckle filtering: compare matching only
    defaults.sgbm.speckleWindow = 0;
    config::PipelineConfig base;
    if (int rc = loadSettings(o.config, o.sets, base, defaults); rc != kExitOk) return rc;
    if (int rc = checkReportDestination("--csv", o.csv); rc != kExitOk) return rc;
    if (int rc = checkReportDestination("--markdown", o.markdown); rc != kExitOk) return rc;
    base.stereo.threads = o.threads;
    auto windows = ints(o.windows, "windows");
    if (!windows) return failUsage(windows.error());
    auto ranges = ints(o.ranges, "ranges");
    if (!ranges) return failUsage(ranges.error());
    std::vector<cv::Size> sizes;
    for (const auto& s : text::split(o.resolutions, ',')) {
        int w = 0, h = 0;
        if (!text::parseSize(s, w, h) || w < 32 || h < 32 || w > 8192 || h > 8192)
            return failUsage("--resolutions: '" + s + "' is not WIDTHxHEIGHT (32..8192)");
        sizes.emplace_back(w, h);
    }
    if (o.pipeline) return benchPipeline(o, base, sizes);
    const auto& registry = config::Registry::instance();
    const auto matcherNames = text::split(o.matchers, ',');
    for (const auto& m : matcherNames) {
        config::PipelineConfig c = base;  // stereo.algorithm's choices are the matchers: its refusal lists them
        if (Status s = registry.set(c, "stereo.algorithm", param::Value{m}); !s) return failUsage("--matchers: " + s.message());
    }
    if (!o.simd.empty() && !stereo::local::restrictTarget(o.simd)) {
        std::string list;
        for (const auto& t : stereo::local::availableTargets()) list += " " + t;
        return failUsage("--simd: target '" + o.simd + "' is not available here (available:" + list + ")");
    }
    // Every value of the grid goes through the registry's validation before anything is timed: a window or a
    // range the matcher does not take is an error naming the key, not a timed and labelled point.
    auto windowKey = [](const std::string& matcher) {
        return matcher == "sad"      ? "sad.window"
               : matcher == "census" ? "shd.window"
               : matcher == "sgm"    ? "census.window"  // SGM has no aggregation window: its window is the census descriptor's
               : matcher == "bm"     ? "bm.block_size"
                                     : "sgbm.block_size";
    };
    for (const int range : *ranges) {
        config::PipelineConfig c = base;
        if (Status s = registry.set(c, "stereo.num_disparities", param::Value{range}); !s) return failUsage("--ranges: " + s.message());
    }
    std::vector<std::string> skipped;  ///< grid points a matcher cannot run, said on stderr and in the markdown
    for (const int window : *windows) {
        int takenBy = 0;
        for (const auto& name : matcherNames) {
            config::PipelineConfig c = base;
            if (registry.set(c, windowKey(name), param::Value{window})) ++takenBy;
            else skipped.push_back(name + " window " + std::to_string(window) + " (outside " + windowKey(name) + "'s range)");
        }
        if (takenBy == 0) {
            config::PipelineConfig c = base;
            return failUsage("--windows: " + registry.set(c, windowKey(matcherNames.front()), param::Value{window}).message());
        }
    }
    const int threads = o.threads > 0 ? o.threads : cv::getNumberOfCPUs();
    std::fprintf(stderr, "bench: %d threads, SIMD %s, %d runs per point after one warm-up\n", threads, stereo::local::activeTarget(), o.runs);

    std::vector<BenchRow> rows;
    for (const cv::Size size : sizes) {
        const auto [left, right] = benchPair(size.width, size.height);
        for (int range : *ranges) {
            for (int window : *windows) {
                for (const auto& name : matcherNames) {
                    config::PipelineConfig c = base;
                    if (Status s = registry.set(c, "stereo.algorithm", param::Value{name}); !s) return fail(s.message());
                    if (!registry.set(c, windowKey(name), param::Value{window})) continue;  // listed in `skipped`
                    (void)registry.set(c, "stereo.num_disparities", param::Value{range});  // validated above
                    BenchRow row{name, size.width, size.height, window, range, threads, range, 0, ""};
                    if (name == "bm" || name == "sgbm") row.searched = (range + 15) / 16 * 16;
                    if (row.searched != range) row.note = "searched " + std::to_string(row.searched);
                    if (name == "census") row.note = "census " + std::to_string(c.census.window) + "x" + std::to_string(c.census.window);
                    if (name == "sgm")
                        row.note = param::toText(registry.find("sgm.paths")->get(c)) + " paths, census " + std::to_string(c.census.window) + "x" +
                                   std::to_string(c.census.window);
                    if (range >= size.width / 2) {
                        if (window == windows->front())
                            skipped.push_back(name + " range " + std::to_string(range) + " at " + std::to_string(size.width) + "x" +
                                              std::to_string(size.height) + " (not below half the width)");
                        continue;
                    }
                    auto matcher = stereo::createMatcher(c.matcher());
                    if (!matcher) return fail(matcher.error());
                    stereo::DisparityMap out;
                    std::vector<double> ms;
                    for (int i = 0; i <= o.runs; ++i) {
                        const auto t0 = std::chrono::steady_clock::now();
                        if (Status s = (*matcher)->compute(left, right, out); !s) return fail(s.message());
                        const double t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
                        if (i > 0) ms.push_back(t);  // the first run warms caches and allocations
                    }
                    std::sort(ms.begin(), ms.end());
                    row.msMedian = ms[ms.size() / 2];
                    rows.push_back(row);
                    std::fprintf(stderr, "  %-6s %4dx%-4d window %2d range %3d: %8.2f ms\n", name.c_str(), size.width, size.height, window,
                                 range, row.msMedian);
                }
            }
        }
    }
    for (const auto& s : skipped) std::fprintf(stderr, "bench: skipped %s\n", s.c_str());
    if (rows.empty()) return failUsage("bench: no point of the grid can run (" + std::to_string(skipped.size()) + " skipped, listed above)");
    auto fps = [](const BenchRow& r) { return 1000.0 / r.msMedian; };
    auto mpd = [](const BenchRow& r) { return static_cast<double>(r.width) * r.height * r.numDisparities / (r.msMedian * 1e3); };
    std::ostringstream csv;
    csv << "matcher,width,height,window,num_disparities,threads,ms_median,fps,mpd_per_s\n";
    for (const auto& r : rows) {
        char line[256];
        std::snprintf(line, sizeof line, "%s,%d,%d,%d,%d,%d,%.3f,%.2f,%.1f\n", r.matcher.c_str(), r.width, r.height, r.window,
                      r.numDisparities, r.threads, r.msMedian, fps(r), mpd(r));
        csv << line;
    }
    if (!o.csv.empty()) {
        if (int rc = writeReport(o.csv, csv.str()); rc != kExitOk) return rc;
    } else {
        std::cout << csv.str();
    }
    if (!o.markdown.empty()) {
        std::ostringstream md;
        md << "| matcher | resolution | window | disparities | threads | ms (median) | frames/s | Mpd/s | note |\n"
           << "|---|---|---:|---:|---:|---:|---:|---:|---|\n";
        for (const auto& r : rows) {
            char line[320];
            std::snprintf(line, sizeof line, "| %s | %dx%d | %d | %d | %d | %.2f | %.1f | %.0f | %s |\n", r.matcher.c_str(), r.width,
                          r.height, r.window, r.numDisparities, r.threads, r.msMedian, fps(r), mpd(r), r.note.c_str());
            md << line;
        }
        if (!skipped.empty()) {
            md << "\nNot timed (the matcher does not take them): ";
            for (std::size_t i = 0; i < skipped.size(); ++i) md << (i ? "; " : "") << skipped[i];
            md << ".\n";
        }
        if (int rc = writeReport(o.markdown, md.str()); rc != kExitOk) return rc;
    }
    return kExitOk;
}

}  // namespace

Handler addBenchCommand(CLI::App& app) {
    auto o = std::make_shared<BenchOptions>();
    CLI::App* cmd = app.add_subcommand("bench", "Matcher speed over resolutions x windows x disparity ranges (CSV, markdown)");
    cmd->add_option("--resolutions", o->resolutions, "Comma-separated WIDTHxHEIGHT")->capture_default_str();
    cmd->add_option("--windows", o->windows, "Window sides (sad.window, shd.window, census.window for sgm, bm/sgbm block size)")->capture_default_str();
    cmd->add_option("--ranges", o->ranges, "Numbers of disparities")->capture_default_str();
    cmd->add_option("--matchers", o->matchers, "Matchers to time")->capture_default_str();
    cmd->add_option("--runs", o->runs, "Timed runs per point (median reported) after one warm-up")->capture_default_str()->check(CLI::Range(1, 1000));
    cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")->capture_default_str()->check(CLI::Range(0, 64));
    cmd->add_option("--simd", o->simd, "Restrict Parallax's kernels to one SIMD target (e.g. AVX2, SSE4, SCALAR)");
    cmd->add_option("--csv", o->csv, "Write CSV here (default: stdout)");
    cmd->add_option("--markdown", o->markdown, "Write a markdown table here");
    cmd->add_flag("--pipeline", o->pipeline, "Time the whole path (pair to obstacles) with the config's matcher and filters, pipelined and serial");
    cmd->add_option("--frames", o->frames, "Frames per --pipeline run")->capture_default_str()->check(CLI::Range(2, 10000));
    cmd->add_option("--config", o->config, "YAML config for the matchers' other settings");
    cmd->add_option("--set", o->sets, "Override a parameter, key=value (repeatable)");
    return [o] { return benchCommand(*o); };
}

}  // namespace parallax::cli
