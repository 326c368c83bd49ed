#pragma once
/// StereoSource: the one interface every input implements (files, video, V4L2, GStreamer).
#include <memory>
#include <optional>
#include <string>

#include "base/frame.hpp"
#include "base/status.hpp"

namespace parallax::capture {

struct SourceInfo {
    std::string uri;          ///< as opened
    std::string description;  ///< human summary, e.g. "image sequence, 40 pairs"
    cv::Size size;            ///< size of one view; empty until known
    std::int64_t frameCount = -1;  ///< -1: unknown or endless (live)
    double fps = 0.0;              ///< nominal rate; 0 when unknown
    bool live = false;             ///< live sources may drop frames, files never do
    bool seekable = false;
    std::string calibrationPath;   ///< from ?calibration= or the clip; empty when none
    std::string selfMaskPath;      ///< from ?self_mask= (calib/self_mask.hpp); empty when none
};

class StereoSource {
public:
    virtual ~StereoSource() = default;
    /// Next pair; std::nullopt at the end of a finite source; an error when it cannot be read.
    virtual Result<std::optional<StereoFrame>> read() = 0;
    /// Positions the source so that the next read() returns frame `index`.
    virtual Status seek(std::int64_t index);
    virtual const SourceInfo& info() const = 0;
};

/// Opens any source URI except `sample:` (see pipeline/sources.hpp for that). Documented in README:
///   pair:LEFT,RIGHT   seq:LEFTDIR,RIGHTDIR | seq:LEFTGLOB,RIGHTGLOB   video:PATH?layout=sbs|tb | video:LEFT,RIGHT
///   v4l2:/dev/videoN?layout=sbs|y16 | v4l2:/dev/videoA,/dev/videoB   gst:PIPELINE
/// Every source accepts ?calibration=FILE; sequences accept ?fps=N.
Result<std::unique_ptr<StereoSource>> openSource(const std::string& uri);

}  // namespace parallax::capture
