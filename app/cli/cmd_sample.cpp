// parallax-cli sample: generate a synthetic stereo clip with exact ground truth.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "progress.hpp"
#include "sim/clip.hpp"

namespace parallax::cli {

Handler addSampleCommand(CLI::App& app) {
    auto spec = std::make_shared<sim::SceneSpec>();
    auto out = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand("sample", "Generate a synthetic stereo flight clip with ground truth (open it as sample:DIR)");
    cmd->add_option("--out", *out, "Folder to write the clip into")->required();
    cmd->add_option("--seed", spec->seed, "Scene seed: different seeds place different obstacles")->capture_default_str();
    cmd->add_option("--frames", spec->frames, "Number of frames")->capture_default_str()->check(CLI::Range(1, 100000));
    cmd->add_option("--speed", spec->speedMps, "Forward speed in m/s")->capture_default_str()->check(CLI::Range(0.0, 50.0));
    cmd->add_option("--fps", spec->fps, "Frame rate")->capture_default_str()->check(CLI::Range(0.1, 1000.0));
    cmd->add_option("--width", spec->width, "Image width")->capture_default_str()->check(CLI::Range(16, 4096));
    cmd->add_option("--height", spec->height, "Image height")->capture_default_str()->check(CLI::Range(16, 4096));
    return [spec, out] {
        if (!std::isfinite(spec->speedMps) || !std::isfinite(spec->fps)) return failUsage("sample: --speed and --fps must be numbers");
        ProgressBar bar("sample", spec->frames);
        Status s = sim::writeClip(*spec, *out, [&](int done, int) { bar.update(done); });
        bar.finish();
        if (!s) return fail(s.message());
        std::printf("wrote %d frames (%dx%d, seed %u, %.2f m/s) to %s; open it as sample:%s\n", spec->frames, spec->width, spec->height,
                    spec->seed, spec->speedMps, out->c_str(), out->c_str());
        return kExitOk;
    };
}

}  // namespace parallax::cli
