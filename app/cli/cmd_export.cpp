// parallax-cli export: writes the drone bundle (config + calibration + manifest) that `fly` runs.
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "base/strings.hpp"
#include "config/config_io.hpp"
#include "deploy/bundle.hpp"
#include "pipeline/sources.hpp"

namespace parallax::cli {
namespace {

struct ExportOptions {
    std::string config, calibration, out, imageSize, selfMask;
    std::vector<std::string> sets;
};

int exportCommand(const ExportOptions& o) {
    config::PipelineConfig cfg;
    if (int rc = loadSettings(o.config, o.sets, cfg); rc != kExitOk) return rc;
    calib::StereoCalibration calibration;
    if (!o.calibration.empty()) {
        cv::Size size;
        if (!o.imageSize.empty() && !text::parseSize(o.imageSize, size.width, size.height))
            return failUsage("--image-size: '" + o.imageSize + "' is not WIDTHxHEIGHT");
        auto c = calib::loadCalibration(o.calibration, size);
        if (!c) return fail(c.error());
        calibration = *c;
    } else {
        auto sample = pipeline::openAnySource("sample:");  // the sample clip's calibration
        if (!sample) return fail(sample.error());
        calibration = sample->calibration;
        // Documented, and scripts rely on it; but a bundle for a real drone wants its own cameras.
        std::fprintf(stderr, "warning: no --calibration given: the bundle carries the synthetic sample clip's calibration (%dx%d, "
                             "f = %.1f px, B = %.3f m), not a real camera's; give --calibration FILE for a drone\n",
                     calibration.imageSize.width, calibration.imageSize.height, calibration.K1.at<double>(0, 0), calibration.baselineM());
    }
    if (!o.selfMask.empty())
        if (Status s = pipeline::applySelfMaskFile(calibration, o.selfMask); !s) return fail(s.message());
    if (Status s = deploy::writeBundle(o.out, cfg, calibration, std::string("parallax-cli ") + PARALLAX_VERSION); !s) return fail(s.message());
    std::printf("bundle written to %s (config.yaml, calibration.yaml %dx%d, manifest.json with SHA-256 checksums)\n", o.out.c_str(),
                calibration.imageSize.width, calibration.imageSize.height);
    if (!calibration.selfMask.empty()) std::printf("%s\n", calib::describeSelfMask(calibration.selfMask, calibration.imageSize).c_str());
    return kExitOk;
}

}  // namespace

Handler addExportCommand(CLI::App& app) {
    auto o = std::make_shared<ExportOptions>();
    CLI::App* cmd = app.add_subcommand("export", "Write the drone bundle (validated config, calibration, checksummed manifest) for `fly`");
    cmd->add_option("--config", o->config, "YAML config file (default: the defaults)");
    cmd->add_option("--set", o->sets, "Override a parameter, key=value (repeatable)");
    cmd->add_option("--calibration", o->calibration, "Calibration file (default: the sample clip's)");
    cmd->add_option("--self-mask", o->selfMask, "YAML of polygons where the vehicle's own parts are in view (self_mask_left, self_mask_right); written into the bundle's calibration.yaml");
    cmd->add_option("--image-size", o->imageSize, "WIDTHxHEIGHT, for a calibration file that gives no image size (KITTI)");
    cmd->add_option("--out", o->out, "Bundle folder to write: a new folder, or an earlier bundle (replaced atomically); anything else is refused")->required();
    return [o] { return exportCommand(*o); };
}

}  // namespace parallax::cli
