#include "capture/v4l2/decode.hpp"

#include <opencv2/imgcodecs.hpp>
#include <utility>

#include "capture/frame_layout.hpp"

namespace parallax::capture::v4l2 {

std::string fourccText(std::uint32_t c) {
    std::string s;
    for (int i = 0; i < 4; ++i) {
        const char ch = static_cast<char>((c >> (8 * i)) & 0xFF);
        s += (ch >= 32 && ch < 127) ? ch : '?';
    }
    return s;
}

bool isSupportedFormat(std::uint32_t c) {
    return c == kGrey || c == kY16 || c == kYuyv || c == kMjpeg || c == kY8I || c == kY12I || c == kY16I;
}

namespace {

int bytesPerPixel(std::uint32_t c) {
    if (c == kGrey || c == kMjpeg) return 1;
    if (c == kY16 || c == kYuyv || c == kY8I) return 2;
    if (c == kY12I) return 3;
    if (c == kY16I) return 4;
    return 0;
}

Status sizeError(const BufferFormat& f, std::size_t size, std::size_t needed) {
    return Status::error("V4L2 " + fourccText(f.fourcc) + " " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                         ": buffer holds " + std::to_string(size) + " bytes, needs " + std::to_string(needed));
}

/// One decoded image: the whole view (mono) or its two halves, exchanged when swap=1 (every format comes through here
/// or swaps on its own, so swap=1 cannot be lost for one of them).
Status finishMonoOrSplit(cv::Mat full, StereoLayout layout, bool swapViews, cv::Mat& left, cv::Mat& right) {
    if (layout == StereoLayout::Mono) {
        left = std::move(full);
        right.release();
        return Status::ok();
    }
    Status s = splitViews(full, Layout::SideBySide, left, right, "V4L2 side-by-side frame");
    if (s && swapViews) std::swap(left, right);
    return s;
}

}  // namespace

Status decodeFrame(const std::uint8_t* data, std::size_t size, const BufferFormat& f, StereoLayout layout, bool swapViews,
                   cv::Mat& left, cv::Mat& right) {
    if (!isSupportedFormat(f.fourcc)) return Status::error("V4L2 pixel format " + fourccText(f.fourcc) + " is not supported");
    if (f.width <= 0 || f.height <= 0) return Status::error("V4L2 frame has no size");
    if (f.fourcc == kMjpeg) {
        cv::Mat decoded;
        try {
            decoded = cv::imdecode(cv::Mat(1, static_cast<int>(size), CV_8U, const_cast<std::uint8_t*>(data)), cv::IMREAD_COLOR);
        } catch (const cv::Exception&) {
            decoded.release();
        }
        if (decoded.empty()) return Status::error("V4L2 MJPG frame of " + std::to_string(size) + " bytes does not decode");
        if (decoded.cols != f.width || decoded.rows != f.height)
            return Status::error("V4L2 MJPG frame decodes to " + std::to_string(decoded.cols) + "x" +
                                 std::to_string(decoded.rows) + ", expected " + std::to_string(f.width) + "x" + std::to_string(f.height));
        return finishMonoOrSplit(std::move(decoded), layout, swapViews, left, right);
    }
    const int bpp = bytesPerPixel(f.fourcc);
    const std::size_t stride = f.bytesPerLine > 0 ? static_cast<std::size_t>(f.bytesPerLine) : static_cast<std::size_t>(f.width) * bpp;
    if (stride < static_cast<std::size_t>(f.width) * bpp)
        return Status::error("V4L2 " + fourccText(f.fourcc) + ": bytes per line " + std::to_string(stride) + " is below the row size");
    const std::size_t needed = stride * static_cast<std::size_t>(f.height - 1) + static_cast<std::size_t>(f.width) * bpp;
    if (size < needed) return sizeError(f, size, needed);

    const bool interleaved = layout == StereoLayout::Interleaved;
    const bool packedPair = f.fourcc == kY8I || f.fourcc == kY12I || f.fourcc == kY16I;
    if (packedPair && !interleaved)
        return Status::error("V4L2 " + fourccText(f.fourcc) + " always carries two interleaved views; use layout=y16");
    if (interleaved && !(packedPair || f.fourcc == kY16))
        return Status::error("V4L2 " + fourccText(f.fourcc) + " does not interleave two views; use layout=sbs");

    if (interleaved) {
        const bool wide = f.fourcc == kY12I || f.fourcc == kY16I;
        cv::Mat a(f.height, f.width, wide ? CV_16U : CV_8U), b(f.height, f.width, wide ? CV_16U : CV_8U);
        for (int y = 0; y < f.height; ++y) {
            const std::uint8_t* row = data + stride * static_cast<std::size_t>(y);
            if (!wide) {  // Y16 (Tara) and Y8I: byte 0 = first view, byte 1 = second view
                auto* pa = a.ptr<std::uint8_t>(y);
                auto* pb = b.ptr<std::uint8_t>(y);
                for (int x = 0; x < f.width; ++x) {
                    pa[x] = row[2 * x];
                    pb[x] = row[2 * x + 1];
                }
            } else if (f.fourcc == kY12I) {  // 24 bits: first view = low 12 bits, second = next 12
                auto* pa = a.ptr<std::uint16_t>(y);
                auto* pb = b.ptr<std::uint16_t>(y);
                for (int x = 0; x < f.width; ++x) {
                    const std::uint8_t* p = row + 3 * x;
                    const std::uint32_t v = p[0] | (static_cast<std::uint32_t>(p[1]) << 8) | (static_cast<std::uint32_t>(p[2]) << 16);
                    pa[x] = static_cast<std::uint16_t>(v & 0xFFF);
                    pb[x] = static_cast<std::uint16_t>(v >> 12);
                }
            } else {  // Y16I: two little-endian 16-bit words, first view first
                auto* pa = a.ptr<std::uint16_t>(y);
                auto* pb = b.ptr<std::uint16_t>(y);
                for (int x = 0; x < f.width; ++x) {
                    const std::uint8_t* p = row + 4 * x;
                    pa[x] = static_cast<std::uint16_t>(p[0] | (p[1] << 8));
                    pb[x] = static_cast<std::uint16_t>(p[2] | (p[3] << 8));
                }
            }
        }
        left = std::move(a);
        right = std::move(b);
        if (swapViews) std::swap(left, right);
        return Status::ok();
    }

    cv::Mat full;
    if (f.fourcc == kGrey) {
        full = cv::Mat(f.height, f.width, CV_8U, const_cast<std::uint8_t*>(data), stride).clone();
    } else if (f.fourcc == kY16) {
        full = cv::Mat(f.height, f.width, CV_16U);
        for (int y = 0; y < f.height; ++y) {
            const std::uint8_t* row = data + stride * static_cast<std::size_t>(y);
            auto* out = full.ptr<std::uint16_t>(y);
            for (int x = 0; x < f.width; ++x) out[x] = static_cast<std::uint16_t>(row[2 * x] | (row[2 * x + 1] << 8));
        }
    } else {  // YUYV: luma only; the matchers work on grey
        full = cv::Mat(f.height, f.width, CV_8U);
        for (int y = 0; y < f.height; ++y) {
            const std::uint8_t* row = data + stride * static_cast<std::size_t>(y);
            auto* out = full.ptr<std::uint8_t>(y);
            for (int x = 0; x < f.width; ++x) out[x] = row[2 * x];
        }
    }
    return finishMonoOrSplit(std::move(full), layout, swapViews, left, right);
}

}  // namespace parallax::capture::v4l2
