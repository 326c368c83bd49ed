#include "capture/v4l2/v4l2_source.hpp"

#include <cmath>

namespace parallax::capture::v4l2 {
namespace {

Result<std::vector<std::uint32_t>> preferredFormats(const std::string& name) {
    if (name.empty()) return std::vector<std::uint32_t>{};
    if (name == "GREY") return std::vector<std::uint32_t>{kGrey};
    if (name == "Y16") return std::vector<std::uint32_t>{kY16};
    if (name == "YUYV") return std::vector<std::uint32_t>{kYuyv};
    if (name == "MJPG" || name == "MJPEG") return std::vector<std::uint32_t>{kMjpeg};
    if (name == "Y8I") return std::vector<std::uint32_t>{kY8I};
    if (name == "Y12I") return std::vector<std::uint32_t>{kY12I};
    if (name == "Y16I") return std::vector<std::uint32_t>{kY16I};
    return Status::error("v4l2: format '" + name + "' is not one of GREY, Y16, YUYV, MJPG, Y8I, Y12I, Y16I");
}

}  // namespace

Result<std::unique_ptr<V4l2Source>> V4l2Source::open(const SourceUri& uri, SourceInfo info) {
    if (Status s = uri.checkOptions({"layout", "width", "height", "fps", "format", "swap", "calibration", "self_mask", "timeout_ms"}); !s) return s;
    const auto devices = uri.bodyParts();
    if (devices.empty() || devices.size() > 2 || devices[0].empty())
        return Status::error("v4l2: expected v4l2:/dev/videoN or v4l2:/dev/videoA,/dev/videoB, got '" + uri.body + "'");
    std::unique_ptr<V4l2Source> s(new V4l2Source);
    const std::string layout = uri.option("layout", "sbs");
    if (devices.size() == 2) s->m_layout = StereoLayout::Mono;
    else if (layout == "sbs") s->m_layout = StereoLayout::SideBySide;
    else if (layout == "y16") s->m_layout = StereoLayout::Interleaved;
    else return Status::error("v4l2: layout '" + layout + "' is not sbs or y16");
    s->m_swap = uri.option("swap", "0") == "1";
    auto formats = preferredFormats(uri.option("format"));
    if (!formats) return formats.status();
    if (formats->empty() && s->m_layout == StereoLayout::Interleaved) *formats = {kY16, kY8I, kY12I, kY16I};
    if (formats->empty() && s->m_layout != StereoLayout::Interleaved) *formats = {kGrey, kYuyv, kY16, kMjpeg};
    auto widthOpt = uri.integer("width", 0, 0, 16384), heightOpt = uri.integer("height", 0, 0, 16384);
    auto fpsOpt = uri.number("fps", 0, 0, 10000);
    auto timeoutOpt = uri.integer("timeout_ms", 2000, 100, 600000);
    for (const Status& bad : {widthOpt.status(), heightOpt.status(), fpsOpt.status(), timeoutOpt.status()})
        if (!bad) return bad;
    const int width = *widthOpt, height = *heightOpt;
    const double fps = *fpsOpt;
    s->m_timeoutMs = *timeoutOpt;

    auto first = Device::open(devices[0]);
    if (!first) return first.status();
    s->m_first = std::move(*first);
    if (Status st = s->m_first->configure(*formats, width, height, fps); !st) return st;
    if (devices.size() == 2) {
        auto second = Device::open(devices[1]);
        if (!second) return second.status();
        s->m_second = std::move(*second);
        if (Status st = s->m_second->configure(*formats, width, height, fps); !st) return st;
        const auto& a = s->m_first->format();
        const auto& b = s->m_second->format();
        if (a.width != b.width || a.height != b.height)
            return Status::error(devices[1] + ": frame size " + std::to_string(b.width) + "x" + std::to_string(b.height) +
                                 " differs from " + devices[0] + " (" + std::to_string(a.width) + "x" + std::to_string(a.height) + ")");
    }
    if (Status st = s->m_first->start(); !st) return st;
    if (s->m_second)
        if (Status st = s->m_second->start(); !st) return st;
    const auto& f = s->m_first->format();
    info.size = s->m_layout == StereoLayout::SideBySide ? cv::Size(f.width / 2, f.height) : cv::Size(f.width, f.height);
    info.fps = s->m_first->fps();
    info.live = true;
    info.description = s->m_first->info().card + " (" + fourccText(f.fourcc) + " " + std::to_string(f.width) + "x" +
                       std::to_string(f.height) + (devices.size() == 2 ? ", paired with " + devices[1] : "") + ")";
    s->m_info = std::move(info);
    return s;
}

Result<cv::Mat> V4l2Source::readMono(Device& d, double& timestamp, bool& monotonic) {
    auto raw = d.dequeue(m_timeoutMs);
    if (!raw) return raw.status();
    cv::Mat view, unused;
    if (Status st = decodeFrame(raw->bytes.data(), raw->bytes.size(), d.format(), StereoLayout::Mono, false, view, unused); !st)
        return Status::error(d.info().path + ": " + st.message());
    timestamp = raw->timestampS;
    monotonic = raw->monotonic;
    return view;
}

Result<std::optional<StereoFrame>> V4l2Source::read() {
    StereoFrame frame;
    double t = 0;
    bool monotonic = false;
    if (!m_second) {
        auto raw = m_first->dequeue(m_timeoutMs);
        if (!raw) return raw.status();
        if (Status st = decodeFrame(raw->bytes.data(), raw->bytes.size(), m_first->format(), m_layout, m_swap, frame.left, frame.right); !st)
            return Status::error(m_info.uri + ": " + st.message());
        t = raw->timestampS;
        monotonic = raw->monotonic;
    } else {
        // Pair by driver timestamp: keep reading the older stream until both are within half a frame.
        double ta = 0, tb = 0;
        bool ma = false, mb = false;
        auto a = readMono(*m_first, ta, ma);
        if (!a) return a.status();
        auto b = readMono(*m_second, tb, mb);
        if (!b) return b.status();
        const double tolerance = 0.5 / (m_info.fps > 0 ? m_info.fps : 30.0);
        for (int tries = 0; tries < 8 && std::abs(ta - tb) > tolerance; ++tries) {
            if (ta < tb) {
                a = readMono(*m_first, ta, ma);
                if (!a) return a.status();
            } else {
                b = readMono(*m_second, tb, mb);
                if (!b) return b.status();
            }
        }
        if (std::abs(ta - tb) > tolerance)
            return Status::error(m_info.uri + ": the two cameras' timestamps differ by " + std::to_string(std::abs(ta - tb) * 1000) +
                                 " ms; they cannot be paired");
        frame.left = std::move(*a);
        frame.right = std::move(*b);
        if (m_swap) std::swap(frame.left, frame.right);
        t = std::min(ta, tb);
        monotonic = ma && mb;
    }
    // The driver's monotonic stamp is when the frame was captured (start or end of exposure, per driver); other
    // clocks cannot be compared with ours, and the engine stamps the read time instead.
    if (monotonic) frame.captureNs = static_cast<std::int64_t>(t * 1e9);
    if (m_firstTimestamp < 0) m_firstTimestamp = t;
    frame.timestampS = t - m_firstTimestamp;
    frame.index = m_next++;
    return std::optional<StereoFrame>(std::move(frame));
}

}  // namespace parallax::capture::v4l2
