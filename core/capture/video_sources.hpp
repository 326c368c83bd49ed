#pragma once
/// Sources backed by cv::VideoCapture: video files (one combined or two separate) and GStreamer.
#include <memory>
#include <opencv2/videoio.hpp>

#include "capture/frame_layout.hpp"
#include "capture/stereo_source.hpp"

namespace parallax::capture {

class GstCapture;

class VideoSource : public StereoSource {
public:
    ~VideoSource() override;
    /// One combined file (two views in each frame, split by `layout`).
    static Result<std::unique_ptr<VideoSource>> openCombined(const std::string& path, Layout layout, SourceInfo info);
    /// Two files, one per view, read in lock step.
    static Result<std::unique_ptr<VideoSource>> openPair(const std::string& left, const std::string& right, SourceInfo info);
    /// A GStreamer pipeline; "! appsink" is appended when missing. Live. Opening and each read give up after
    /// timeoutS (and on SIGINT/SIGTERM) instead of blocking: see gst_capture.hpp.
    static Result<std::unique_ptr<VideoSource>> openGStreamer(const std::string& pipeline, Layout layout, SourceInfo info,
                                                              double timeoutS);

    Result<std::optional<StereoFrame>> read() override;
    Status seek(std::int64_t index) override;
    const SourceInfo& info() const override { return m_info; }

private:
    VideoSource();
    cv::VideoCapture m_first, m_second;  ///< m_second open only for a file pair
    std::unique_ptr<GstCapture> m_gst;   ///< instead of both, for a GStreamer pipeline
    double m_timeoutS = 5;
    Layout m_layout = Layout::SideBySide;
    SourceInfo m_info;
    std::int64_t m_next = 0;
    double m_startTick = 0;
};

}  // namespace parallax::capture
