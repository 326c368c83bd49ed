#include "capture/video_sources.hpp"

#include <filesystem>

#include "capture/gst_capture.hpp"
#include <opencv2/core/utility.hpp>

namespace parallax::capture {
namespace {

Status openFile(cv::VideoCapture& cap, const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return Status::error(path + ": no such video file");
    try {
        if (!cap.open(path, cv::CAP_FFMPEG)) return Status::error(path + ": cannot open video (unknown format or unreadable)");
    } catch (const cv::Exception& e) {
        return Status::error(path + ": cannot open video: " + e.what());
    }
    return Status::ok();
}

void fillFromCapture(cv::VideoCapture& cap, SourceInfo& info) {
    info.fps = cap.get(cv::CAP_PROP_FPS);
    const double n = cap.get(cv::CAP_PROP_FRAME_COUNT);
    info.frameCount = n > 0 ? static_cast<std::int64_t>(n) : -1;
}

}  // namespace

Result<std::unique_ptr<VideoSource>> VideoSource::openCombined(const std::string& path, Layout layout, SourceInfo info) {
    std::unique_ptr<VideoSource> s(new VideoSource);
    if (Status st = openFile(s->m_first, path); !st) return st;
    s->m_layout = layout;
    fillFromCapture(s->m_first, info);
    const int w = static_cast<int>(s->m_first.get(cv::CAP_PROP_FRAME_WIDTH));
    const int h = static_cast<int>(s->m_first.get(cv::CAP_PROP_FRAME_HEIGHT));
    info.size = layout == Layout::SideBySide ? cv::Size(w / 2, h) : cv::Size(w, h / 2);
    info.seekable = true;
    info.description = std::string("video file, ") + (layout == Layout::SideBySide ? "side-by-side" : "top-bottom");
    s->m_info = std::move(info);
    return s;
}

Result<std::unique_ptr<VideoSource>> VideoSource::openPair(const std::string& left, const std::string& right, SourceInfo info) {
    std::unique_ptr<VideoSource> s(new VideoSource);
    if (Status st = openFile(s->m_first, left); !st) return st;
    if (Status st = openFile(s->m_second, right); !st) return st;
    fillFromCapture(s->m_first, info);
    const cv::Size ls(static_cast<int>(s->m_first.get(cv::CAP_PROP_FRAME_WIDTH)), static_cast<int>(s->m_first.get(cv::CAP_PROP_FRAME_HEIGHT)));
    const cv::Size rs(static_cast<int>(s->m_second.get(cv::CAP_PROP_FRAME_WIDTH)), static_cast<int>(s->m_second.get(cv::CAP_PROP_FRAME_HEIGHT)));
    if (ls != rs)
        return Status::error(right + ": frame size " + std::to_string(rs.width) + "x" + std::to_string(rs.height) +
                             " differs from " + left + " (" + std::to_string(ls.width) + "x" + std::to_string(ls.height) + ")");
    const double rightCount = s->m_second.get(cv::CAP_PROP_FRAME_COUNT);
    if (info.frameCount > 0 && rightCount > 0) info.frameCount = std::min<std::int64_t>(info.frameCount, static_cast<std::int64_t>(rightCount));
    info.size = ls;
    info.seekable = true;
    info.description = "two video files";
    s->m_info = std::move(info);
    return s;
}

VideoSource::VideoSource() = default;
VideoSource::~VideoSource() = default;

Result<std::unique_ptr<VideoSource>> VideoSource::openGStreamer(const std::string& pipelineIn, Layout layout, SourceInfo info, double timeoutS) {
    std::string pipeline = pipelineIn;
    if (pipeline.find("appsink") == std::string::npos) pipeline += " ! videoconvert ! appsink";
    std::unique_ptr<VideoSource> s(new VideoSource);
    auto gst = GstCapture::open(pipeline, timeoutS);
    if (!gst) return gst.status();
    s->m_gst = std::move(*gst);
    s->m_timeoutS = timeoutS;
    s->m_layout = layout;
    info.fps = s->m_gst->fps();
    const cv::Size size = s->m_gst->frameSize();
    if (size.width > 0 && size.height > 0)
        info.size = layout == Layout::SideBySide ? cv::Size(size.width / 2, size.height) : cv::Size(size.width, size.height / 2);
    info.live = true;
    info.description = "GStreamer pipeline";
    s->m_info = std::move(info);
    s->m_startTick = static_cast<double>(cv::getTickCount());
    return s;
}

Result<std::optional<StereoFrame>> VideoSource::read() {
    cv::Mat a, b;
    if (m_gst) {
        auto frame = m_gst->read(m_timeoutS);
        if (!frame) return frame.status();
        if (frame->empty()) return Status::error(m_info.uri + ": stream ended or failed");
        a = std::move(*frame);
    }
    try {
        if (!m_gst && (!m_first.read(a) || a.empty())) {
            if (m_info.live) return Status::error(m_info.uri + ": stream ended or failed");
            return std::optional<StereoFrame>{};
        }
        if (m_second.isOpened() && (!m_second.read(b) || b.empty())) return std::optional<StereoFrame>{};
    } catch (const cv::Exception& e) {
        return Status::error(m_info.uri + ": read failed: " + e.what());
    }
    StereoFrame f;
    if (m_second.isOpened()) {
        f.left = std::move(a);
        f.right = std::move(b);
    } else if (Status st = splitViews(a, m_layout, f.left, f.right, m_info.uri); !st) {
        return st;
    }
    if (m_info.size.empty()) m_info.size = f.left.size();
    f.index = m_next++;
    if (m_info.live)
        f.timestampS = (static_cast<double>(cv::getTickCount()) - m_startTick) / cv::getTickFrequency();
    else
        f.timestampS = m_info.fps > 0 ? static_cast<double>(f.index) / m_info.fps : 0.0;
    return std::optional<StereoFrame>(std::move(f));
}

Status VideoSource::seek(std::int64_t index) {
    if (m_info.live) return StereoSource::seek(index);
    if (index < 0 || (m_info.frameCount > 0 && index >= m_info.frameCount))
        return Status::error(m_info.uri + ": frame " + std::to_string(index) + " is outside the video");
    m_first.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(index));
    if (m_second.isOpened()) m_second.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(index));
    m_next = index;
    return Status::ok();
}

}  // namespace parallax::capture
