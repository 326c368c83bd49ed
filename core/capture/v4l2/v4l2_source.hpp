#pragma once
#include <memory>

#include "capture/source_uri.hpp"
#include "capture/stereo_source.hpp"
#include "capture/v4l2/device.hpp"

namespace parallax::capture::v4l2 {

/// Live stereo from one device (side-by-side or interleaved) or two devices paired by timestamp.
class V4l2Source : public StereoSource {
public:
    static Result<std::unique_ptr<V4l2Source>> open(const SourceUri& uri, SourceInfo info);
    Result<std::optional<StereoFrame>> read() override;
    const SourceInfo& info() const override { return m_info; }

private:
    V4l2Source() = default;
    Result<cv::Mat> readMono(Device& d, double& timestamp, bool& monotonic);

    std::unique_ptr<Device> m_first, m_second;
    StereoLayout m_layout = StereoLayout::SideBySide;
    bool m_swap = false;
    SourceInfo m_info;
    std::int64_t m_next = 0;
    double m_firstTimestamp = -1;
    int m_timeoutMs = 2000;
};

}  // namespace parallax::capture::v4l2
