// parallax-cli sample: generate a synthetic stereo clip with exact ground truth.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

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
    auto scene = std::make_shared<std::string>(sim::sceneKindName(sim::SceneKind::Field));
    std::vector<std::string> sceneNames;
    for (sim::SceneKind k : sim::kSceneKinds) sceneNames.push_back(sim::sceneKindName(k));
    cmd->add_option("--scene", *scene,
                    "field (obstacles on an open field), street (lane, kerbs, parked cars, facades, a wire), "
                    "room (floor, low-texture walls, furniture) or forest (a trail between bare trees, a branch across it)")
        ->capture_default_str()
        ->check(CLI::IsMember(sceneNames));
    // Camera effects: --realistic sets a small drone camera's; each option below overrides one of them.
    struct Effects {
        bool realistic = false;
        std::optional<double> noise, gain, offset, vignetting, exposureMs, pitch, roll;
    };
    auto fx = std::make_shared<Effects>();
    cmd->add_flag("--realistic", fx->realistic,
                  "A real camera's effects: noise 2 grey levels, right view gain 1.08 and offset -4, vignetting 0.35, "
                  "8 ms exposure (motion blur), pitch sway 4 deg, roll 3 deg");
    cmd->add_option("--noise", fx->noise, "Sensor noise, standard deviation in grey levels")->check(CLI::Range(0.0, 50.0));
    cmd->add_option("--right-gain", fx->gain, "Right view's exposure relative to the left's")->check(CLI::Range(0.25, 4.0));
    cmd->add_option("--right-offset", fx->offset, "Right view's black level offset, grey levels")->check(CLI::Range(-100.0, 100.0));
    cmd->add_option("--vignetting", fx->vignetting, "Share of brightness lost in the image corners")->check(CLI::Range(0.0, 0.9));
    cmd->add_option("--exposure-ms", fx->exposureMs, "Shutter time in ms: motion blur over the camera's motion")->check(CLI::Range(0.0, 500.0));
    cmd->add_option("--pitch-deg", fx->pitch, "Amplitude of the nose-down pitch sway, degrees (0.4 Hz)")->check(CLI::Range(-45.0, 45.0));
    cmd->add_option("--roll-deg", fx->roll, "Amplitude of the roll sway, degrees (0.27 Hz)")->check(CLI::Range(-45.0, 45.0));
    return [spec, out, scene, fx] {
        if (!std::isfinite(spec->speedMps) || !std::isfinite(spec->fps)) return failUsage("sample: --speed and --fps must be numbers");
        spec->scene = *sim::sceneKindFromName(*scene);  // checked by CLI::IsMember
        if (fx->realistic) spec->camera = sim::CameraEffects::realistic();
        sim::CameraEffects& c = spec->camera;
        c.noiseSigma = fx->noise.value_or(c.noiseSigma);
        c.rightGain = fx->gain.value_or(c.rightGain);
        c.rightOffset = fx->offset.value_or(c.rightOffset);
        c.vignetting = fx->vignetting.value_or(c.vignetting);
        c.exposureS = fx->exposureMs ? *fx->exposureMs / 1000.0 : c.exposureS;
        c.pitchDeg = fx->pitch.value_or(c.pitchDeg);
        c.rollDeg = fx->roll.value_or(c.rollDeg);
        ProgressBar bar("sample", spec->frames);
        Status s = sim::writeClip(*spec, *out, [&](int done, int) { bar.update(done); });
        bar.finish();
        if (!s) return fail(s.message());
        const bool ideal = spec->camera == sim::CameraEffects{};
        std::printf("wrote %d frames (%s, %dx%d, seed %u, %.2f m/s, %s camera) to %s; open it as sample:%s\n", spec->frames,
                    sim::sceneKindName(spec->scene), spec->width, spec->height, spec->seed, spec->speedMps, ideal ? "ideal" : "real",
                    out->c_str(), out->c_str());
        return kExitOk;
    };
}

}  // namespace parallax::cli
