// parallax-cli info: build facts, and what a source and its calibration look like.
#include <hwy/targets.h>

#include <cstdio>
#include <iostream>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/version.hpp>

#include "calib/rectifier.hpp"
#include "commands.hpp"
#include "pipeline/sources.hpp"
#include "config/pipeline_config.hpp"
#include "stereo/matcher.hpp"

namespace parallax::cli {

Handler addInfoCommand(CLI::App& app) {
    auto source = std::make_shared<std::string>();
    auto calibration = std::make_shared<std::string>();
    auto selfMask = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand("info", "Show build information, or a source's size, rate and calibration");
    cmd->add_option("--source", *source, "Source URI to describe");
    cmd->add_option("--calibration", *calibration, "Calibration file (wins over the source's own)");
    cmd->add_option("--self-mask", *selfMask, "YAML of polygons where the vehicle's own parts are in view (replaces the calibration's own)");
    return [source, calibration, selfMask] {
        std::printf("parallax-cli %s\nOpenCV %s, %d CPU threads\nSIMD targets:", PARALLAX_VERSION, CV_VERSION, cv::getNumberOfCPUs());
        for (auto t : hwy::SupportedAndGeneratedTargets()) std::printf(" %s", hwy::TargetName(t));
        std::printf("\n");
        if (source->empty()) {
            if (!calibration->empty() || !selfMask->empty()) return failUsage("--calibration and --self-mask describe a source: give --source too");
            return kExitOk;
        }
        auto opened = pipeline::openAnySource(*source, *calibration, {}, *selfMask);
        if (!opened) return fail(opened.error());
        const auto& i = opened->source->info();
        // A single pair has no rate: "1 frame", not "1 frames, 0 frames/s".
        const std::string frames =
            i.frameCount < 0 ? "endless" : std::to_string(i.frameCount) + (i.frameCount == 1 ? " frame" : " frames");
        char rate[48] = "";
        if (i.fps > 0) std::snprintf(rate, sizeof rate, ", %.3g frames/s", i.fps);
        std::printf("source: %s\n  %s\n  view size %dx%d, %s%s%s\n", i.uri.c_str(), i.description.c_str(), i.size.width,
                    i.size.height, frames.c_str(), rate, i.live ? ", live" : "");
        calib::Rectifier r;
        if (Status s = r.configure(opened->calibration, {}); !s) return fail(s.message());
        std::printf("calibration: %s%s\n  rectified f = %.3f px, baseline = %.4f m, principal point (%.2f, %.2f)%s\n",
                    opened->calibration.origin.c_str(),
                    opened->calibrationIsNominal && opened->calibration.origin.rfind("nominal", 0) != 0 ? " (nominal)" : "", r.focalPx(), r.baselineM(),
                    r.principalPoint().x, r.principalPoint().y, r.passThrough() ? ", input already rectified" : "");
        const calib::SelfMask& mask = opened->calibration.selfMask;
        if (!mask.empty()) {
            // The rectified share is what is dropped: a polygon outside the rectified crop (rectify.alpha) drops nothing.
            auto rectifiedShare = [&](int view) {
                const cv::Mat& m = r.selfMask(view);
                return m.empty() ? 0.0 : 100.0 * cv::countNonZero(m) / static_cast<double>(m.total());
            };
            std::printf("  %s; in the rectified views left %.1f %%, right %.1f %%\n",
                        calib::describeSelfMask(mask, opened->calibration.imageSize).c_str(), rectifiedShare(0), rectifiedShare(1));
        }
        for (const auto& w : opened->calibration.warnings()) std::printf("  warning: %s (export and fly refuse this calibration)\n", w.c_str());
        const stereo::MatcherSettings defaults = config::PipelineConfig{}.matcher();
        const double fB = r.focalPx() * r.baselineM();
        const int count = stereo::searchedDisparities(defaults, r.imageSize(), fB), dmax = defaults.stereo.minDisparity + count - 1;
        std::printf("  with the default disparity search (stereo.min_range_m %.3g m): %d disparities, seeing from %.2f m\n",
                    defaults.stereo.minRangeM, count, dmax > 0 ? fB / dmax : 0.0);
        if (!opened->clipDir.empty()) std::printf("clip folder: %s\n", opened->clipDir.c_str());
        return kExitOk;
    };
}

}  // namespace parallax::cli
