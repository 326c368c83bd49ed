// parallax-cli run: process a source and write per-frame outputs.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "base/pfm.hpp"
#include "capture/sensor_tracks.hpp"
#include "stereo/disparity_colormap.hpp"
#include "commands.hpp"
#include "pipeline/clip_recorder.hpp"
#include "config/config_io.hpp"
#include "config/registry.hpp"
#include "capture/paced_source.hpp"
#include "flight/mavlink_output.hpp"
#include "pipeline/engine.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/sources.hpp"
#include "progress.hpp"
#include "pipeline/result_io.hpp"
#include "stop_signal.hpp"

namespace parallax::cli {
namespace {

struct RunOptions {
    std::string source;
    std::string config;
    std::string calibration;
    std::string selfMask;
    std::vector<std::string> sets;
    std::string out;
    std::string recordMavlink;
    std::string recordClip;
    std::int64_t frames = -1;
    std::int64_t start = 0;
    std::string telemetry, range;
    bool saveImages = false;
    bool stats = false;
    bool serial = false;
    bool loop = false;
    bool pace = false;
};


struct StageStats {
    std::vector<std::pair<std::string, std::vector<double>>> samples;
    void add(const std::string& stage, double ms) {
        for (auto& [name, v] : samples)
            if (name == stage) {
                v.push_back(ms);
                return;
            }
        samples.push_back({stage, {ms}});
    }
    void print() {
        std::printf("%-12s %10s %10s\n", "stage", "median ms", "p99 ms");
        for (auto& [name, v] : samples) {
            std::sort(v.begin(), v.end());
            const double median = v[v.size() / 2];
            const double p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(v.size())))];
            std::printf("%-12s %10.2f %10.2f\n", name.c_str(), median, p99);
        }
    }
};

/// run --out: a new folder, or one that holds only outputs of earlier runs (NNNNNN + one of the per-frame
/// endings of pipeline::frameOutputSuffixes, obstacles.jsonl); a folder with anything else in it, or a file, is
/// refused untouched. When the run has written frames, the earlier run's outputs it did not rewrite (by name, not
/// by file time: SD cards and network mounts keep coarse or foreign clocks) are removed, so no stale frame of a
/// longer earlier run passes for this run's; when it wrote none, an earlier run's outputs stay as they were and a
/// folder this run created is removed again.
class OutputFolder {
public:
    static bool isRunOutput(const std::string& name) {
        if (name == "obstacles.jsonl") return true;
        std::size_t digits = 0;
        while (digits < name.size() && std::isdigit(static_cast<unsigned char>(name[digits]))) ++digits;
        if (digits < 6) return false;
        const std::string suffix = name.substr(digits);
        const auto& known = pipeline::frameOutputSuffixes();
        return std::find(known.begin(), known.end(), suffix) != known.end();
    }

    static Result<OutputFolder> prepare(const std::string& dir) {
        namespace fs = std::filesystem;
        OutputFolder out;
        out.m_dir = dir;
        std::error_code ec;
        const auto state = fs::status(dir, ec);
        if (state.type() == fs::file_type::not_found) {
            fs::create_directories(dir, ec);
            if (ec) return Status::error("--out " + dir + ": cannot create the folder: " + ec.message());
            out.m_created = true;
            return out;
        }
        if (state.type() != fs::file_type::directory) return Status::error("--out " + dir + ": exists and is not a folder");
        for (const auto& entry : fs::directory_iterator(dir, ec)) {
            const std::string name = entry.path().filename().string();
            if (!entry.is_regular_file() || !isRunOutput(name))
                return Status::error("--out " + dir + ": holds '" + name +
                                     "', which parallax-cli run does not write; give a new folder or one with only an earlier run's outputs "
                                     "(nothing was changed)");
            out.m_earlier.push_back(name);
        }
        if (ec) return Status::error("--out " + dir + ": cannot list: " + ec.message());
        return out;
    }

    /// Files this run wrote (called from the engine's finish thread, one frame at a time).
    void wrote(const std::vector<std::string>& paths) {
        for (const auto& p : paths) m_written.insert(std::filesystem::path(p).filename().string());
    }

    /// Returns what was tidied, for a note on stderr (empty when nothing was).
    std::string finish(bool wroteFrames) {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (!wroteFrames) {
            if (m_created) fs::remove(m_dir, ec);  // empty: nothing was written into it
            return {};
        }
        m_written.insert("obstacles.jsonl");
        std::size_t removed = 0;
        for (const auto& name : m_earlier)
            if (!m_written.count(name) && fs::remove(fs::path(m_dir) / name, ec)) ++removed;
        return removed ? "note: removed " + std::to_string(removed) + " output file(s) of an earlier run in " + m_dir + " that this run did not rewrite" : "";
    }

private:
    std::string m_dir;
    bool m_created = false;
    std::vector<std::string> m_earlier;
    std::set<std::string> m_written;
};

int runCommand(const RunOptions& o) {
    config::PipelineConfig cfg;
    if (int rc = loadSettings(o.config, o.sets, cfg); rc != kExitOk) return rc;

    ProgressBar sampleBar("generating sample", 0);
    auto opened = pipeline::openAnySource(o.source, o.calibration, [&](int done, int total) {
        if (done == 1) std::cerr << "generating the sample clip (first use) ...\n";
        (void)total;
        sampleBar.update(done);
    }, o.selfMask);
    if (!opened) return fail(opened.error());
    auto& source = *opened->source;
    capture::SensorTracks tracks;
    {
        auto t = !o.telemetry.empty() || !o.range.empty() ? capture::SensorTracks::load(o.telemetry, o.range)
                 : !opened->clipDir.empty()               ? capture::SensorTracks::fromClip(opened->clipDir)
                                                          : Result<capture::SensorTracks>(capture::SensorTracks{});
        if (!t) return fail(t.error());
        tracks = std::move(*t);
    }
    pipeline::Pipeline pipe;
    if (Status s = pipe.configure(cfg, opened->calibration); !s) return fail(s.message());
    for (const auto& w : opened->calibration.warnings()) std::cerr << "warning: " << w << " (export and fly refuse this calibration)\n";
    if (!opened->calibration.selfMask.empty())
        std::cerr << calib::describeSelfMask(opened->calibration.selfMask, opened->calibration.imageSize) << ": dropping what sees it\n";
    if (o.start > 0)
        if (Status s = source.seek(o.start); !s) return fail(s.message());

    auto output = OutputFolder::prepare(o.out);
    if (!output) return failUsage(output.error());
    const std::string obstaclesPath = (std::filesystem::path(o.out) / "obstacles.jsonl").string();
    std::ofstream obstaclesOut;  // opened at the first frame: a run that fails before it leaves an earlier one's intact
    StageStats stats;
    flight::MavlinkOutput mavlinkRecording(cfg, flight::MavlinkOutput::TimeBase::FrameTimes);
    if (!o.recordMavlink.empty())
        if (Status s = mavlinkRecording.openRecording(o.recordMavlink); !s) {
            output->finish(false);
            return fail(s.message());
        }

    std::unique_ptr<pipeline::ClipRecorder> recorder;
    if (!o.recordClip.empty()) {
        auto r = pipeline::ClipRecorder::start(o.recordClip, {o.source, cfg, opened->calibration});
        if (!r) {
            output->finish(false);
            return fail("--record: " + r.error());
        }
        recorder = std::move(*r);
    }

    std::int64_t total = source.info().frameCount > 0 && !o.loop ? source.info().frameCount - o.start : -1;
    if (o.frames >= 0 && (total < 0 || o.frames < total)) total = o.frames;
    ProgressBar bar("run", total);
    std::int64_t done = 0;
    double matchMs = 0;
    Status writeError = Status::ok();
    auto sink = [&](pipeline::FrameResult&& result) {
        // On the engine's finish thread, in frame order.
        if (!writeError) return;
        std::vector<std::string> written;
        const Status s = pipeline::writeFrameOutputs(result, o.out, o.saveImages, &written);
        output->wrote(written);
        if (!s) {
            writeError = s;
            requestStop();
            return;
        }
        if (!obstaclesOut.is_open()) {
            obstaclesOut.open(obstaclesPath, std::ios::trunc);
            if (!obstaclesOut) {
                writeError = Status::error(obstaclesPath + ": cannot write");
                requestStop();
                return;
            }
        }
        obstaclesOut << pipeline::obstaclesJson(result) << "\n";
        if (!obstaclesOut) {
            writeError = Status::error(obstaclesPath + ": write failed (disk full?)");
            requestStop();
            return;
        }
        if (!o.recordMavlink.empty()) (void)mavlinkRecording.publish(result);
        for (const auto& st : result.stageTimes) {
            if (st.stage == pipeline::Stage::Match) matchMs += st.ms;
            stats.add(name(st.stage), st.ms);
        }
        stats.add("total", result.totalMs);
        stats.add("latency", result.latencyMs);
        ++done;
        bar.update(done);
    };
    installStopHandlers();
    Status status = Status::ok();
    std::uint64_t dropped = 0;
    for (;;) {  // once, or with --loop until --frames (the clip starts again at --start)
        capture::PacedSource paced(source);  // --pace: at the recording's frame times, as the camera delivered them
        pipeline::Engine engine(pipe, o.pace ? static_cast<capture::StereoSource&>(paced) : source, tracks, sink,
                                {o.frames < 0 ? -1 : o.frames - done, !o.serial, {}, recorder.get()});
        status = engine.run();
        dropped += engine.framesDropped();
        if (!status || !writeError || stopRequested() || !o.loop || (o.frames >= 0 && done >= o.frames)) break;
        if (Status s = source.seek(o.start); !s) {
            status = Status::error("--loop: " + s.message());
            break;
        }
    }
    obstaclesOut.close();
    const std::string tidied = output->finish(done > 0);
    if (!tidied.empty()) std::fprintf(stderr, "%s\n", tidied.c_str());
    const Status recorded = recorder ? recorder->finish() : Status::ok();
    if (!status && stopRequested()) status = Status::ok();  // a signal that ended a blocking read is a stop, not a failure
    if (!status) {
        bar.finish();
        return fail(status.message());
    }
    if (!recorded) {
        bar.finish();
        return fail("--record: " + recorded.message());
    }
    if (!writeError) {
        bar.finish();
        return fail(writeError.message());
    }
    bar.finish();
    const double elapsed = bar.elapsedS();
    const std::string matcher = param::toText(config::Registry::instance().find("stereo.algorithm")->get(pipe.config()));
    std::printf("processed %lld frame%s from %s in %.2f s (%.1f frames/s; matcher %s, %.1f ms/frame matching)\n",
                static_cast<long long>(done), done == 1 ? "" : "s", source.info().uri.c_str(), elapsed,
                done / std::max(elapsed, 1e-9), matcher.c_str(), done ? matchMs / done : 0.0);
    if (done == 0) {  // outputs are written from the first frame on: a folder that was there keeps what it held
        std::printf("no frame processed: nothing written to %s\n", std::filesystem::absolute(o.out).string().c_str());
    } else {
        std::printf("results in %s: NNNNNN_left.png, NNNNNN_right.png (rectified), NNNNNN_disparity.pfm (px, inf = invalid), "
                    "NNNNNN_disparity.png (16-bit, px*16, 0 = invalid)\n",
                    std::filesystem::absolute(o.out).string().c_str());
        std::printf("obstacles per frame in %s\n", obstaclesPath.c_str());
    }
    if (recorder)
        std::printf("recorded %lld raw frames into %s (open it with --source sample:%s)\n", static_cast<long long>(recorder->framesWritten()),
                    o.recordClip.c_str(), o.recordClip.c_str());
    if (o.stats && done > 0) stats.print();
    if (dropped > 0) std::printf("dropped %llu frames (live source faster than processing)\n", static_cast<unsigned long long>(dropped));
    for (const auto& [reason, count] : pipe.rejectionCounts())
        std::printf("rejected sensor inputs: %llu x %s\n", static_cast<unsigned long long>(count), describe(reason).c_str());
    if (!stopRequested()) return kExitOk;
    // A live source, or a clip looped with no --frames, has no end: a signal is how such a run ends. A clip cut short
    // by one left partial outputs, which a script must not take for the whole clip: the shell's status of a process
    // the signal ended, 128 + its number (130 for SIGINT, 143 for SIGTERM). A signal after the last frame cut nothing.
    const int signal = stopSignal();
    const bool endless = source.info().live || (o.loop && o.frames < 0);
    if (endless || signal == 0 || (total >= 0 && done >= total)) {
        std::printf("stopped by signal\n");
        return kExitOk;
    }
    std::fprintf(stderr, "run: stopped by signal after %lld frame%s: the outputs in %s are partial\n", static_cast<long long>(done),
                 done == 1 ? "" : "s", o.out.c_str());
    return 128 + signal;
}

}  // namespace

Handler addRunCommand(CLI::App& app) {
    auto o = std::make_shared<RunOptions>();
    CLI::App* cmd = app.add_subcommand("run", "Process a stereo source and write rectified views and disparity per frame");
    cmd->add_option("--source", o->source, "Source URI (see parallax-cli --help), e.g. sample:")->required();
    cmd->add_option("--config", o->config, "YAML config file (strict: any problem and nothing is applied)");
    cmd->add_option("--set", o->sets, "Override a parameter, key=value (repeatable; coerced to the nearest valid value)");
    cmd->add_option("--calibration", o->calibration, "Calibration file (wins over the source's own)");
    cmd->add_option("--self-mask", o->selfMask, "YAML of polygons where the vehicle's own parts are in view (self_mask_left, self_mask_right; raw image px): disparities that see them are dropped. Replaces the calibration's own");
    cmd->add_option("--out", o->out, "Output folder for NNNNNN_{left,right}.png and NNNNNN_disparity.{pfm,png}")->required();
    cmd->add_option("--frames", o->frames, "Stop after this many frames")->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 40));
    cmd->add_option("--start", o->start, "First frame to process (seekable sources)")->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 40));
    cmd->add_flag("--loop", o->loop, "Start the clip again when it ends (until --frames; soak tests)");
    cmd->add_flag("--pace", o->pace, "Replay a recording at its frame times instead of as fast as possible (live sources pace themselves)");
    cmd->add_option("--telemetry", o->telemetry, "Telemetry CSV (time_s,speed_mps); default: the clip's telemetry.csv");
    cmd->add_option("--range", o->range, "Range-sensor CSV (time_s,sensor_id,distance_m); default: the clip's range.csv");
    cmd->add_flag("--save-images", o->saveImages, "Also write NNNNNN_<stage>.png for the intermediate images");
    cmd->add_flag("--stats", o->stats, "Print median and p99 time of each stage, and the end-to-end latency");
    cmd->add_option("--record", o->recordClip, "Record the raw input stream (lossless, with frame times, the sensor inputs and the "
                                               "config) into the new clip folder DIR; it opens again as sample:DIR");
    cmd->add_option("--record-mavlink", o->recordMavlink, "Write the OBSTACLE_DISTANCE + HEARTBEAT bytes `fly` would send to FILE (.tlog layout)");
    cmd->add_flag("--serial", o->serial, "One frame at a time (no capture thread, no overlap): for comparison");
    return [o] { return runCommand(*o); };
}

}  // namespace parallax::cli
