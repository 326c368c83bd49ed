#include "capture/v4l2/device.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "base/strings.hpp"

namespace parallax::capture::v4l2 {
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
    int r;
    do {
        r = ::ioctl(fd, request, arg);
    } while (r == -1 && errno == EINTR);
    return r;
}

std::string errnoHint(int err) {
    switch (err) {
        case ENOENT: return "no such device (is the camera plugged in? see 'parallax-cli devices')";
        case EACCES: return "permission denied (add the user to the 'video' group)";
        case EBUSY: return "device is busy (another program is using it)";
        case ENODEV: return "device was unplugged or disappeared";
        case ENXIO: return "device is not present";
        default: return std::strerror(err);
    }
}

}  // namespace

Status Device::fail(const std::string& what, int err) const {
    return Status::error(m_path + ": " + what + ": " + errnoHint(err));
}

Result<std::unique_ptr<Device>> Device::open(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        const int err = errno;
        return Status::error(path + ": cannot open: " + errnoHint(err));
    }
    std::unique_ptr<Device> d(new Device(fd, path));
    v4l2_capability cap{};
    if (xioctl(fd, VIDIOC_QUERYCAP, &cap) < 0) return d->fail("not a V4L2 device (VIDIOC_QUERYCAP failed)", errno);
    const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    d->m_info.path = path;
    d->m_info.card = reinterpret_cast<const char*>(cap.card);
    d->m_info.driver = reinterpret_cast<const char*>(cap.driver);
    d->m_info.busInfo = reinterpret_cast<const char*>(cap.bus_info);
    d->m_info.canCapture = (caps & V4L2_CAP_VIDEO_CAPTURE) && (caps & V4L2_CAP_STREAMING);
    for (std::uint32_t i = 0;; ++i) {
        v4l2_fmtdesc fd2{};
        fd2.index = i;
        fd2.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (xioctl(fd, VIDIOC_ENUM_FMT, &fd2) < 0) break;
        FormatDescription f;
        f.fourcc = fd2.pixelformat;
        f.description = reinterpret_cast<const char*>(fd2.description);
        for (std::uint32_t j = 0;; ++j) {
            v4l2_frmsizeenum fs{};
            fs.index = j;
            fs.pixel_format = fd2.pixelformat;
            if (xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &fs) < 0 || fs.type != V4L2_FRMSIZE_TYPE_DISCRETE) break;
            f.sizes.emplace_back(static_cast<int>(fs.discrete.width), static_cast<int>(fs.discrete.height));
        }
        d->m_info.formats.push_back(std::move(f));
    }
    if (!d->m_info.canCapture) return Status::error(path + ": " + d->m_info.card + " is not a streaming capture device");
    return d;
}

Device::~Device() {
    stop();
    for (auto& m : m_buffers)
        if (m.start) ::munmap(m.start, m.length);
    if (m_fd >= 0) ::close(m_fd);
}

Status Device::configure(const std::vector<std::uint32_t>& preferredIn, int width, int height, double fps) {
    std::vector<std::uint32_t> preferred = preferredIn;
    if (preferred.empty()) preferred = {kY16, kY8I, kY12I, kY16I, kGrey, kYuyv, kMjpeg};
    std::uint32_t chosen = 0;
    for (std::uint32_t want : preferred) {
        const bool offered = std::any_of(m_info.formats.begin(), m_info.formats.end(),
                                         [&](const FormatDescription& f) { return f.fourcc == want; });
        if (offered && isSupportedFormat(want)) {
            chosen = want;
            break;
        }
    }
    if (chosen == 0) {
        std::string offered;
        for (const auto& f : m_info.formats) offered += (offered.empty() ? "" : ", ") + fourccText(f.fourcc);
        std::string wanted;
        for (auto w : preferred) wanted += (wanted.empty() ? "" : ", ") + fourccText(w);
        return Status::error(m_path + ": offers no usable pixel format (offers " + (offered.empty() ? "none" : offered) +
                             "; Parallax reads " + wanted + ")");
    }
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(m_fd, VIDIOC_G_FMT, &fmt) < 0) return fail("VIDIOC_G_FMT", errno);
    fmt.fmt.pix.pixelformat = chosen;
    if (width > 0 && height > 0) {
        fmt.fmt.pix.width = static_cast<std::uint32_t>(width);
        fmt.fmt.pix.height = static_cast<std::uint32_t>(height);
    }
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(m_fd, VIDIOC_S_FMT, &fmt) < 0) return fail("cannot set format " + fourccText(chosen), errno);
    if (fmt.fmt.pix.pixelformat != chosen)
        return Status::error(m_path + ": driver refused pixel format " + fourccText(chosen));
    if (width > 0 && height > 0 && (static_cast<int>(fmt.fmt.pix.width) != width || static_cast<int>(fmt.fmt.pix.height) != height))
        return Status::error(m_path + ": driver offers " + std::to_string(fmt.fmt.pix.width) + "x" + std::to_string(fmt.fmt.pix.height) +
                             " instead of the requested " + std::to_string(width) + "x" + std::to_string(height));
    m_format = {chosen, static_cast<int>(fmt.fmt.pix.width), static_cast<int>(fmt.fmt.pix.height),
                static_cast<int>(fmt.fmt.pix.bytesperline)};
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (fps > 0) {
        parm.parm.capture.timeperframe.numerator = 1000;
        parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(fps * 1000));
        xioctl(m_fd, VIDIOC_S_PARM, &parm);  // best effort: many drivers fix the rate
    }
    if (xioctl(m_fd, VIDIOC_G_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator > 0)
        m_fps = static_cast<double>(parm.parm.capture.timeperframe.denominator) / parm.parm.capture.timeperframe.numerator;
    return Status::ok();
}

Status Device::start(int bufferCount) {
    v4l2_requestbuffers req{};
    req.count = static_cast<std::uint32_t>(bufferCount);
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(m_fd, VIDIOC_REQBUFS, &req) < 0) return fail("cannot allocate buffers (VIDIOC_REQBUFS)", errno);
    if (req.count < 2) return Status::error(m_path + ": driver granted only " + std::to_string(req.count) + " buffer");
    for (std::uint32_t i = 0; i < req.count; ++i) {
        v4l2_buffer buf{};
        buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buf.memory = V4L2_MEMORY_MMAP;
        buf.index = i;
        if (xioctl(m_fd, VIDIOC_QUERYBUF, &buf) < 0) return fail("VIDIOC_QUERYBUF", errno);
        void* p = ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, m_fd, buf.m.offset);
        if (p == MAP_FAILED) return fail("mmap of capture buffer failed", errno);
        m_buffers.push_back({p, buf.length});
        if (xioctl(m_fd, VIDIOC_QBUF, &buf) < 0) return fail("VIDIOC_QBUF", errno);
    }
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(m_fd, VIDIOC_STREAMON, &type) < 0) return fail("cannot start streaming", errno);
    m_streaming = true;
    return Status::ok();
}

Result<RawFrame> Device::dequeue(int timeoutMs) {
    if (!m_streaming) return Status::error(m_path + ": not streaming");
    pollfd pfd{m_fd, POLLIN, 0};
    const int pr = ::poll(&pfd, 1, timeoutMs);
    if (pr < 0) return fail("poll", errno);
    if (pr == 0) return Status::error(m_path + ": no frame within " + std::to_string(timeoutMs) + " ms (camera stalled?)");
    if (pfd.revents & (POLLERR | POLLHUP)) return fail("capture failed", ENODEV);
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(m_fd, VIDIOC_DQBUF, &buf) < 0) return fail("cannot dequeue frame", errno);
    RawFrame f;
    if (buf.index < m_buffers.size()) {
        const auto* p = static_cast<const std::uint8_t*>(m_buffers[buf.index].start);
        const std::size_t used = std::min<std::size_t>(buf.bytesused, m_buffers[buf.index].length);
        f.bytes.assign(p, p + used);
    }
    f.timestampS = static_cast<double>(buf.timestamp.tv_sec) + static_cast<double>(buf.timestamp.tv_usec) * 1e-6;
    f.sequence = buf.sequence;
    f.monotonic = (buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    if (xioctl(m_fd, VIDIOC_QBUF, &buf) < 0) return fail("cannot requeue buffer", errno);
    if (buf.flags & V4L2_BUF_FLAG_ERROR) return Status::error(m_path + ": driver marked the frame as corrupt");
    return f;
}

void Device::stop() {
    if (!m_streaming) return;
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(m_fd, VIDIOC_STREAMOFF, &type);
    m_streaming = false;
}

std::vector<DeviceInfo> listDevices() {
    std::vector<std::string> paths;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/dev", ec)) {
        const std::string name = e.path().filename().string();
        if (text::startsWith(name, "video")) paths.push_back(e.path().string());
    }
    std::sort(paths.begin(), paths.end(), text::naturalLess);
    std::vector<DeviceInfo> devices;
    for (const auto& p : paths) {
        auto d = Device::open(p);
        if (d) devices.push_back((*d)->info());
    }
    return devices;
}

}  // namespace parallax::capture::v4l2
