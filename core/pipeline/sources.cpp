#include "pipeline/sources.hpp"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "base/log.hpp"
#include "base/strings.hpp"
#include "capture/source_uri.hpp"
#include "sim/clip.hpp"

namespace parallax::pipeline {
namespace fs = std::filesystem;

namespace {

/// The source a URI names (a sample clip through its seq: form, with the clip's calibration and frame times as
/// options), without looking up its calibration.
Status openTheSource(const std::string& uri, const std::function<void(int, int)>& sampleProgress, OpenedSource& out) {
    auto parsed = capture::parseSourceUri(uri);
    if (!parsed) return parsed.status();
    std::string resolved = uri;
    if (parsed->scheme == "sample") {
        if (Status s = parsed->checkOptions({"calibration", "self_mask"}); !s) return s;
        std::string dir = parsed->body;
        if (dir.empty()) {
            auto d = sim::ensureDefaultSample(sampleProgress);
            if (!d) return d.status();
            dir = *d;
        } else if (!fs::exists(fs::path(dir) / "clip.json")) {
            return Status::error(dir + ": not a Parallax clip (no clip.json; make one with 'parallax-cli sample --out " + dir + "')");
        }
        out.clipDir = dir;
        std::string calibration = parsed->option("calibration", (fs::path(dir) / "calibration.yaml").string());
        double fps = 10;
        try {
            std::ifstream meta(fs::path(dir) / "clip.json");
            fps = nlohmann::json::parse(meta).at("spec").at("fps").get<double>();
        } catch (const nlohmann::json::exception& e) {
            return Status::error((fs::path(dir) / "clip.json").string() + ": unreadable clip description: " + e.what());
        }
        resolved = "seq:" + (fs::path(dir) / "left").string() + "," + (fs::path(dir) / "right").string() +
                   "?calibration=" + calibration + "&fps=" + text::formatDouble(fps);  // "10", not "10.000000"
        // Recorded clips carry their frames' real times (live cameras are not evenly paced).
        if (fs::exists(fs::path(dir) / "frames.csv")) resolved += "&timestamps=" + (fs::path(dir) / "frames.csv").string();
        if (const std::string mask = parsed->option("self_mask"); !mask.empty()) resolved += "&self_mask=" + mask;
    }
    auto source = capture::openSource(resolved);
    if (!source) return source.status();
    out.source = std::move(*source);
    return Status::ok();
}

}  // namespace

Result<OpenedSource> openAnySource(const std::string& uri, const std::string& calibrationOverride,
                                   const std::function<void(int, int)>& sampleProgress, const std::string& selfMaskPath) {
    OpenedSource out;
    if (Status s = openTheSource(uri, sampleProgress, out); !s) return s;
    const std::string calibPath = !calibrationOverride.empty() ? calibrationOverride : out.source->info().calibrationPath;
    if (!calibPath.empty()) {
        const cv::Size size = out.source->info().size;
        auto c = calib::loadCalibration(calibPath, size);  // KITTI's files give no size: the source's
        if (!c) return c.status();
        if (!size.empty() && c->imageSize != size)
            return Status::error(calibPath + ": calibration is for " + std::to_string(c->imageSize.width) + "x" +
                                 std::to_string(c->imageSize.height) + " images but " + uri + " delivers " +
                                 std::to_string(size.width) + "x" + std::to_string(size.height));
        out.calibration = std::move(*c);
    } else {
        // No calibration: treat the input as rectified with a nominal camera, so disparity still works.
        const cv::Size size = out.source->info().size;
        if (size.empty()) return Status::error(uri + ": no calibration given and the image size is not known yet");
        out.calibration = calib::rectifiedCalibration(size, size.width, 0.1, (size.width - 1) / 2.0, (size.height - 1) / 2.0);
        out.calibration.origin = "nominal (no calibration given)";
        out.calibrationIsNominal = true;
        log::warning(uri + ": no calibration given; assuming rectified input, f = " + std::to_string(size.width) +
                     " px, B = 0.1 m (depths are nominal)");
    }
    const std::string maskPath = !selfMaskPath.empty() ? selfMaskPath : out.source->info().selfMaskPath;
    if (!maskPath.empty())
        if (Status s = applySelfMaskFile(out.calibration, maskPath); !s) return s;
    return out;
}

Result<OpenedSource> openSourceWith(const std::string& uri, const calib::StereoCalibration& calibration) {
    OpenedSource out;
    if (Status s = openTheSource(uri, {}, out); !s) return s;
    out.calibration = calibration;
    return out;
}

Status applySelfMaskFile(calib::StereoCalibration& calibration, const std::string& path) {
    auto mask = calib::loadSelfMask(path);
    if (!mask) return mask.status();
    if (Status s = calib::checkSelfMask(*mask, calibration.imageSize, path); !s) return s;
    calibration.selfMask = std::move(*mask);
    return Status::ok();
}

}  // namespace parallax::pipeline
