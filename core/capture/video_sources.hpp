#pragma once
/// Sources backed by cv::VideoCapture: video files (one combined or two separate) and GStreamer.
#include <memory>
#include <opencv2/videoio.hpp>

#include "capture/frame_layout.hpp"
#include "capture/stereo_source.hpp"

namespace parallax::capture {

class VideoSource : public StereoSource {
public:
    /// One combined file (two views in each frame, split by `layout`).
    static Result<std::unique_ptr<VideoSource>> openCombined(const std::string& path, Layout layout, SourceInfo info);
    /// Two files, one per view, read in lock step.
    static Result<std::unique_ptr<VideoSource>> openPair(const std::string& left, const std::string& right, SourceInfo info);
    /// A GStreamer pipeline; "! appsink" is appended when missing. Live.
    static Result<std::unique_ptr<VideoSource>> openGStreamer(const std::string& pipeline, Layout layout, SourceInfo info);

    Result<std::optional<StereoFrame>> read() override;
    Status seek(std::int64_t index) override;
    const SourceInfo& info() const override { return m_info; }

private:
    VideoSource() = default;
    cv::VideoCapture m_first, m_second;  ///< m_second open only for a file pair
    Layout m_layout = Layout::SideBySide;
    SourceInfo m_info;
    std::int64_t m_next = 0;
    double m_startTick = 0;
};

}  // namespace parallax::capture
