#pragma once
/// A V4L2 capture device driven through the kernel API: RAII file descriptor, format negotiation,
/// mmap streaming. Errors name the device and say what the user can do.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "capture/v4l2/decode.hpp"

namespace parallax::capture::v4l2 {

struct FormatDescription {
    std::uint32_t fourcc = 0;
    std::string description;
    std::vector<cv::Size> sizes;  ///< discrete frame sizes (empty for stepwise devices)
};

struct DeviceInfo {
    std::string path;
    std::string card;    ///< model name from VIDIOC_QUERYCAP
    std::string driver;
    std::string busInfo;
    bool canCapture = false;
    std::vector<FormatDescription> formats;
};

/// One dequeued buffer, copied out of the driver's memory.
struct RawFrame {
    std::vector<std::uint8_t> bytes;
    double timestampS = 0;  ///< driver timestamp, seconds
    bool monotonic = false;  ///< the timestamp is CLOCK_MONOTONIC (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC): a capture time
    std::uint32_t sequence = 0;
};

class Device {
public:
    ~Device();
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    /// Opens and queries the device; fails when missing, not permitted, or not a capture device.
    static Result<std::unique_ptr<Device>> open(const std::string& path);

    const DeviceInfo& info() const { return m_info; }
    /// Picks the first of `preferred` that the device offers (every supported one when empty) and
    /// sets it with the requested size (0 = the device's current) and rate (0 = unchanged).
    Status configure(const std::vector<std::uint32_t>& preferred, int width, int height, double fps);
    const BufferFormat& format() const { return m_format; }
    double fps() const { return m_fps; }
    Status start(int bufferCount = 4);
    /// Waits up to timeoutMs for a frame. ENODEV means the camera was unplugged.
    Result<RawFrame> dequeue(int timeoutMs);
    void stop();

private:
    explicit Device(int fd, std::string path) : m_fd(fd), m_path(std::move(path)) {}
    Status fail(const std::string& what, int err) const;

    int m_fd = -1;
    std::string m_path;
    DeviceInfo m_info;
    BufferFormat m_format;
    double m_fps = 0;
    struct Mapping {
        void* start = nullptr;
        std::size_t length = 0;
    };
    std::vector<Mapping> m_buffers;
    bool m_streaming = false;
};

/// Every /dev/video* node that answers VIDIOC_QUERYCAP, in natural order.
std::vector<DeviceInfo> listDevices();

}  // namespace parallax::capture::v4l2
