#include <filesystem>

#include <cstdlib>

#include "base/strings.hpp"
#include "capture/image_sources.hpp"
#include "capture/source_uri.hpp"
#include "capture/stereo_source.hpp"
#include "capture/v4l2/v4l2_source.hpp"
#include "capture/video_sources.hpp"

namespace parallax::capture {
namespace {

Result<std::vector<std::string>> twoParts(const SourceUri& u, const char* form) {
    auto parts = u.bodyParts();
    if (parts.size() != 2 || parts[0].empty() || parts[1].empty())
        return Status::error(u.scheme + ": expected " + form + ", got '" + u.body + "'");
    return parts;
}

}  // namespace

Result<std::unique_ptr<StereoSource>> openSource(const std::string& uriText) {
    auto parsed = parseSourceUri(uriText);
    if (!parsed) return parsed.status();
    const SourceUri& u = *parsed;
    SourceInfo info;
    info.uri = uriText;
    info.calibrationPath = u.option("calibration");
    info.selfMaskPath = u.option("self_mask");
    // One file, or a EuRoC pair "CAM0.yaml,CAM1.yaml" (as --calibration takes it): each must exist.
    if (!info.calibrationPath.empty() && !std::filesystem::exists(info.calibrationPath))
        for (const std::string& part : text::split(info.calibrationPath, ','))
            if (!std::filesystem::exists(part)) return Status::error(uriText + ": calibration file " + part + " does not exist");
    // Checked before a camera or a pipeline starts, as the calibration is; read with the calibration afterwards.
    if (!info.selfMaskPath.empty() && !std::filesystem::exists(info.selfMaskPath))
        return Status::error(uriText + ": self mask file " + info.selfMaskPath + " does not exist");

    if (u.scheme == "pair") {
        if (Status s = u.checkOptions({"calibration", "self_mask"}); !s) return s;
        auto parts = twoParts(u, "pair:LEFT,RIGHT");
        if (!parts) return parts.status();
        info.description = "image pair";
        auto s = ImageSequenceSource::create({(*parts)[0]}, {(*parts)[1]}, info);
        if (!s) return s.status();
        return std::unique_ptr<StereoSource>(std::move(*s));
    }
    if (u.scheme == "seq") {
        if (Status s = u.checkOptions({"calibration", "self_mask", "fps", "timestamps"}); !s) return s;
        auto fps = u.number("fps", 10, 0.001, 10000);  // the arguments first, then the files
        if (!fps) return fps.status();
        auto parts = twoParts(u, "seq:LEFTDIR,RIGHTDIR or seq:LEFTGLOB,RIGHTGLOB");
        if (!parts) return parts.status();
        auto left = listImages((*parts)[0]);
        if (!left) return left.status();
        auto right = listImages((*parts)[1]);
        if (!right) return right.status();
        info.fps = *fps;
        info.description = "image sequence, " + std::to_string(left->size()) + " pairs";
        auto s = ImageSequenceSource::create(std::move(*left), std::move(*right), info);
        if (!s) return s.status();
        if (const std::string ts = u.option("timestamps"); !ts.empty())
            if (Status t = (*s)->loadTimestamps(ts); !t) return t;
        return std::unique_ptr<StereoSource>(std::move(*s));
    }
    if (u.scheme == "video") {
        if (Status s = u.checkOptions({"calibration", "self_mask", "layout"}); !s) return s;
        const auto parts = u.bodyParts();
        Result<std::unique_ptr<VideoSource>> s = Status::error("video: expected video:PATH?layout=sbs|tb or video:LEFT,RIGHT");
        if (parts.size() == 2) {
            s = VideoSource::openPair(parts[0], parts[1], info);
        } else if (parts.size() == 1 && !parts[0].empty()) {
            auto layout = parseLayout(u.option("layout", "sbs"), "video");
            if (!layout) return layout.status();
            s = VideoSource::openCombined(parts[0], *layout, info);
        }
        if (!s) return s.status();
        return std::unique_ptr<StereoSource>(std::move(*s));
    }
    if (u.scheme == "gst") {
        if (Status s = u.checkOptions({"calibration", "self_mask", "layout", "timeout_s"}); !s) return s;
        auto layout = parseLayout(u.option("layout", "sbs"), "gst");
        if (!layout) return layout.status();
        auto timeoutS = u.number("timeout_s", 5, 0.1, 3600);
        if (!timeoutS) return timeoutS.status();
        auto s = VideoSource::openGStreamer(u.body, *layout, info, *timeoutS);
        if (!s) return s.status();
        return std::unique_ptr<StereoSource>(std::move(*s));
    }
    if (u.scheme == "v4l2") {
        auto s = v4l2::V4l2Source::open(u, info);
        if (!s) return s.status();
        return std::unique_ptr<StereoSource>(std::move(*s));
    }
    if (u.scheme == "sample")
        return Status::error("sample: sources are opened through the pipeline (pipeline::openAnySource)");
    return Status::error("unknown source scheme '" + u.scheme + "' in '" + uriText + "'\n" + sourceUriHelp());
}

}  // namespace parallax::capture
