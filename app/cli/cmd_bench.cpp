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
#include "sim/scene.hpp"
#include "stereo/local/local_kernels.hpp"
#include "stereo/matcher.hpp"

namespace parallax::cli {
namespace {

struct BenchOptions {
    std::string resolutions = "320x240,640x480,1024x768";
    std::string windows = "3,5,7,9,11,13";
    std::string ranges = "20,40,60,80,100,120,128,256";
    std::string matchers = "sad,census,bm,sgbm";
    std::string csv, markdown, config;
    std::vector<std::string> sets;
    int runs = 5;
    int threads = 0;
    std::string simd;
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

/// A realistic textured pair at the requested size: a frame of the synthetic flight.
std::pair<cv::Mat, cv::Mat> benchPair(int w, int h) {
    sim::SceneSpec spec;
    spec.focalPx = spec.focalPx * w / spec.width;
    spec.width = w;
    spec.height = h;
    spec.baselineM = 0.3;  // wide enough that near obstacles use a large part of a 256 range
    const sim::Scene scene = sim::makeScene(spec);
    const sim::RenderedPair r = sim::renderFrame(scene, spec.frames - 1);
    cv::Mat l, rr;
    cv::cvtColor(r.left, l, cv::COLOR_BGR2GRAY);
    cv::cvtColor(r.right, rr, cv::COLOR_BGR2GRAY);
    return {l, rr};
}

int benchCommand(const BenchOptions& o) {
    config::PipelineConfig base;
    if (!o.config.empty()) {
        auto loaded = config::loadConfigFile(o.config);
        if (!loaded.config) return fail("config not applied:\n" + loaded.report());
        base = *loaded.config;
    } else {
        base.bm.prefilterType = stereo::BmPrefilter::XSobel;  // BM's cheapest prefilter
        base.bm.speckleWindow = 0;                            // no speckle filtering: compare matching only
        base.sgbm.speckleWindow = 0;
    }
    auto notes = config::applyOverrides(base, o.sets);
    if (!notes) return fail(notes.error());
    base.stereo.threads = o.threads;
    auto windows = ints(o.windows, "windows");
    if (!windows) return fail(windows.error());
    auto ranges = ints(o.ranges, "ranges");
    if (!ranges) return fail(ranges.error());
    std::vector<cv::Size> sizes;
    for (const auto& s : text::split(o.resolutions, ',')) {
        int w = 0, h = 0;
        if (std::sscanf(s.c_str(), "%dx%d", &w, &h) != 2 || w < 32 || h < 32 || w > 8192 || h > 8192)
            return fail("--resolutions: '" + s + "' is not WIDTHxHEIGHT (32..8192)");
        sizes.emplace_back(w, h);
    }
    const auto matcherNames = text::split(o.matchers, ',');
    for (const auto& m : matcherNames)
        if (m != "sad" && m != "census" && m != "bm" && m != "sgbm") return fail("--matchers: unknown matcher '" + m + "'");
    if (!o.simd.empty() && !stereo::local::restrictTarget(o.simd)) {
        std::string list;
        for (const auto& t : stereo::local::availableTargets()) list += " " + t;
        return fail("--simd: target '" + o.simd + "' is not available here (available:" + list + ")");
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
                    if (Status s = config::Registry::instance().set(c, "stereo.algorithm", param::Value{name}); !s) return fail(s.message());
                    c.stereo.numDisparities = std::min(range, 256);
                    BenchRow row{name, size.width, size.height, window, range, threads, range, 0, ""};
                    if (name == "sad") c.sad.window = window;
                    if (name == "census") c.shd.window = window;
                    if (name == "bm") {
                        if (window < 5) continue;  // StereoBM's smallest window is 5
                        c.bm.blockSize = window;
                        row.searched = (range + 15) / 16 * 16;
                    }
                    if (name == "sgbm") {
                        if (window > 11) continue;
                        c.sgbm.blockSize = window;
                        row.searched = (range + 15) / 16 * 16;
                    }
                    if (row.searched != range) row.note = "searched " + std::to_string(row.searched);
                    if (name == "census") row.note = "census " + std::to_string(c.census.window) + "x" + std::to_string(c.census.window);
                    if (range >= size.width / 2) continue;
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
        std::ofstream(o.csv) << csv.str();
        std::fprintf(stderr, "wrote %s\n", o.csv.c_str());
    } else {
        std::cout << csv.str();
    }
    if (!o.markdown.empty()) {
        std::ofstream md(o.markdown);
        md << "| matcher | resolution | window | disparities | threads | ms (median) | frames/s | Mpd/s | note |\n"
           << "|---|---|---:|---:|---:|---:|---:|---:|---|\n";
        for (const auto& r : rows) {
            char line[320];
            std::snprintf(line, sizeof line, "| %s | %dx%d | %d | %d | %d | %.2f | %.1f | %.0f | %s |\n", r.matcher.c_str(), r.width,
                          r.height, r.window, r.numDisparities, r.threads, r.msMedian, fps(r), mpd(r), r.note.c_str());
            md << line;
        }
        std::fprintf(stderr, "wrote %s\n", o.markdown.c_str());
    }
    return kExitOk;
}

}  // namespace

Handler addBenchCommand(CLI::App& app) {
    auto o = std::make_shared<BenchOptions>();
    CLI::App* cmd = app.add_subcommand("bench", "Matcher speed over resolutions x windows x disparity ranges (CSV, markdown)");
    cmd->add_option("--resolutions", o->resolutions, "Comma-separated WIDTHxHEIGHT")->capture_default_str();
    cmd->add_option("--windows", o->windows, "Window sides (sad.window, shd.window, bm/sgbm block size)")->capture_default_str();
    cmd->add_option("--ranges", o->ranges, "Numbers of disparities")->capture_default_str();
    cmd->add_option("--matchers", o->matchers, "Matchers to time")->capture_default_str();
    cmd->add_option("--runs", o->runs, "Timed runs per point (median reported) after one warm-up")->capture_default_str()->check(CLI::Range(1, 1000));
    cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")->capture_default_str()->check(CLI::Range(0, 64));
    cmd->add_option("--simd", o->simd, "Restrict Parallax's kernels to one SIMD target (e.g. AVX2, SSE4, SCALAR)");
    cmd->add_option("--csv", o->csv, "Write CSV here (default: stdout)");
    cmd->add_option("--markdown", o->markdown, "Write a markdown table here");
    cmd->add_option("--config", o->config, "YAML config for the matchers' other settings");
    cmd->add_option("--set", o->sets, "Override a parameter, key=value (repeatable)");
    return [o] { return benchCommand(*o); };
}

}  // namespace parallax::cli
