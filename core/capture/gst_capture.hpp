#pragma once
/// cv::VideoCapture on a GStreamer pipeline, with deadlines. OpenCV's GStreamer backend can block without a
/// limit: in open, when the pipeline never prerolls (an unknown first element leaves "videoconvert ! appsink"
/// without a source; an unreachable network stream), and in read, when a stream stalls. Each call here runs
/// on a thread of its own while the caller waits up to the deadline, polling the process's cancellation
/// (SIGINT/SIGTERM, base/cancel.hpp). A call that misses its deadline abandons the capture: the thread is
/// detached and keeps it until GStreamer returns, and every later call fails at once, so nothing hangs.
///
/// Before OpenCV sees the pipeline, GStreamer's own parser checks it (fatal errors on): an unknown element or
/// a bad property is refused at once with GStreamer's message, instead of OpenCV's warnings and a hang.
#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

#include "base/status.hpp"

namespace parallax::capture {

class GstCapture {
public:
    static Result<std::unique_ptr<GstCapture>> open(const std::string& pipeline, double timeoutS);
    ~GstCapture();
    GstCapture(const GstCapture&) = delete;
    GstCapture& operator=(const GstCapture&) = delete;

    /// The next frame; an empty Mat when the stream ended. Fails on a stall longer than timeoutS.
    Result<cv::Mat> read(double timeoutS);
    double fps() const { return m_fps; }
    cv::Size frameSize() const { return m_size; }

    /// GStreamer's parse of a pipeline description: empty when it parses, else GStreamer's reason. Skipped
    /// (empty) where the GStreamer library cannot be loaded; OpenCV then reports what it can.
    static std::string parseProblem(const std::string& pipeline);

    struct State;

private:
    GstCapture() = default;
    std::shared_ptr<State> m_state;
    double m_fps = 0;
    cv::Size m_size;
    std::string m_pipeline;
};

}  // namespace parallax::capture
