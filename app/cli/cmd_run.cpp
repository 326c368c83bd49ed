// parallax-cli run: process a source and write per-frame outputs.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "base/pfm.hpp"
#include "commands.hpp"
#include "config/config_io.hpp"
#include "config/registry.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/sources.hpp"
#include "progress.hpp"

namespace parallax::cli {
namespace {

struct RunOptions {
    std::string source;
    std::string config;
    std::string calibration;
    std::vector<std::string> sets;
    std::string out;
    std::int64_t frames = -1;
    std::int64_t start = 0;
};

volatile std::sig_atomic_t g_stop = 0;

std::string framePrefix(std::int64_t index) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%06lld", static_cast<long long>(index));
    return buf;
}

Status writeOutputs(const pipeline::FrameResult& r, const std::string& dir) {
    const std::string base = (std::filesystem::path(dir) / framePrefix(r.index)).string();
    if (!cv::imwrite(base + "_left.png", r.rectifiedLeft) || !cv::imwrite(base + "_right.png", r.rectifiedRight))
        return Status::error(base + "_left.png: cannot write");
    if (Status s = writePfm(base + "_disparity.pfm", r.disparity.toFloat()); !s) return s;
    if (!cv::imwrite(base + "_disparity.png", r.disparity.toPng16())) return Status::error(base + "_disparity.png: cannot write");
    return Status::ok();
}

int runCommand(const RunOptions& o) {
    config::PipelineConfig cfg;
    if (!o.config.empty()) {
        auto loaded = config::loadConfigFile(o.config);
        if (!loaded.config) return fail("config not applied:\n" + loaded.report());
        cfg = *loaded.config;
    }
    auto notes = config::applyOverrides(cfg, o.sets);
    if (!notes) return fail(notes.error());
    for (const auto& n : *notes) std::cerr << "note: " << n << "\n";
    for (const auto& problem : config::crossCheck(cfg)) return fail(problem);

    ProgressBar sampleBar("generating sample", 0);
    auto opened = pipeline::openAnySource(o.source, o.calibration, [&](int done, int total) {
        if (done == 1) std::cerr << "generating the sample clip (first use) ...\n";
        (void)total;
        sampleBar.update(done);
    });
    if (!opened) return fail(opened.error());
    auto& source = *opened->source;
    pipeline::Pipeline pipe;
    if (Status s = pipe.configure(cfg, opened->calibration); !s) return fail(s.message());
    if (o.start > 0)
        if (Status s = source.seek(o.start); !s) return fail(s.message());

    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec) return fail(o.out + ": cannot create output folder: " + ec.message());

    std::signal(SIGINT, [](int) { g_stop = 1; });
    std::signal(SIGTERM, [](int) { g_stop = 1; });
    std::int64_t total = source.info().frameCount > 0 ? source.info().frameCount - o.start : -1;
    if (o.frames >= 0 && (total < 0 || o.frames < total)) total = o.frames;
    ProgressBar bar("run", total);
    std::int64_t done = 0;
    double matchMs = 0;
    while (!g_stop && (total < 0 || done < total)) {
        auto frame = source.read();
        if (!frame) {
            bar.finish();
            return fail(frame.error());
        }
        if (!frame->has_value()) break;
        auto result = pipe.process(**frame);
        if (!result) {
            bar.finish();
            return fail(result.error());
        }
        if (Status s = writeOutputs(*result, o.out); !s) {
            bar.finish();
            return fail(s.message());
        }
        for (const auto& st : result->stageTimes)
            if (st.stage == "match") matchMs += st.ms;
        ++done;
        bar.update(done);
    }
    bar.finish();
    const double elapsed = bar.elapsedS();
    const std::string matcher = param::toText(config::Registry::instance().find("stereo.algorithm")->get(pipe.config()));
    std::printf("processed %lld frame%s from %s in %.2f s (%.1f frames/s; matcher %s, %.1f ms/frame matching)\n",
                static_cast<long long>(done), done == 1 ? "" : "s", source.info().uri.c_str(), elapsed,
                done / std::max(elapsed, 1e-9), matcher.c_str(), done ? matchMs / done : 0.0);
    std::printf("results in %s: NNNNNN_left.png, NNNNNN_right.png (rectified), NNNNNN_disparity.pfm (px, inf = invalid), "
                "NNNNNN_disparity.png (16-bit, px*16, 0 = invalid)\n",
                std::filesystem::absolute(o.out).string().c_str());
    if (g_stop) std::printf("stopped by signal\n");
    return kExitOk;
}

}  // namespace

Handler addRunCommand(CLI::App& app) {
    auto o = std::make_shared<RunOptions>();
    CLI::App* cmd = app.add_subcommand("run", "Process a stereo source and write rectified views and disparity per frame");
    cmd->add_option("--source", o->source, "Source URI (see parallax-cli --help), e.g. sample:")->required();
    cmd->add_option("--config", o->config, "YAML config file (strict: any problem and nothing is applied)");
    cmd->add_option("--set", o->sets, "Override a parameter, key=value (repeatable; coerced to the nearest valid value)");
    cmd->add_option("--calibration", o->calibration, "Calibration file (wins over the source's own)");
    cmd->add_option("--out", o->out, "Output folder for NNNNNN_{left,right}.png and NNNNNN_disparity.{pfm,png}")->required();
    cmd->add_option("--frames", o->frames, "Stop after this many frames");
    cmd->add_option("--start", o->start, "First frame to process (seekable sources)");
    return [o] { return runCommand(*o); };
}

}  // namespace parallax::cli
