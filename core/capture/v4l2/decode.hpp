#pragma once
/// Pure decoders from a V4L2 buffer to left/right views. No device access, so they are unit tested
/// on synthetic buffers (and fuzzed). Layouts follow docs/notes: in interleaved formats the first
/// byte (or word) in memory is the left view unless `swapViews` is set.
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

#include "base/status.hpp"

namespace parallax::capture::v4l2 {

constexpr std::uint32_t fourcc(char a, char b, char c, char d) {
    return static_cast<std::uint32_t>(a) | (static_cast<std::uint32_t>(b) << 8) | (static_cast<std::uint32_t>(c) << 16) |
           (static_cast<std::uint32_t>(d) << 24);
}
inline constexpr std::uint32_t kGrey = fourcc('G', 'R', 'E', 'Y');
inline constexpr std::uint32_t kY16 = fourcc('Y', '1', '6', ' ');
inline constexpr std::uint32_t kYuyv = fourcc('Y', 'U', 'Y', 'V');
inline constexpr std::uint32_t kMjpeg = fourcc('M', 'J', 'P', 'G');
inline constexpr std::uint32_t kY8I = fourcc('Y', '8', 'I', ' ');
inline constexpr std::uint32_t kY12I = fourcc('Y', '1', '2', 'I');
inline constexpr std::uint32_t kY16I = fourcc('Y', '1', '6', 'I');

std::string fourccText(std::uint32_t code);
/// True for the formats decodeFrame understands.
bool isSupportedFormat(std::uint32_t code);

/// How the device carries two views.
enum class StereoLayout {
    SideBySide,   ///< one image, left half = left view (GREY, Y16, YUYV, MJPG)
    Interleaved,  ///< two views packed per pixel: Y16 read as Tara (two 8-bit), Y8I, Y12I, Y16I
    Mono,         ///< one view only (each device of a two-device pair)
};

struct BufferFormat {
    std::uint32_t fourcc = 0;
    int width = 0;         ///< pixels per row as the device reports them
    int height = 0;
    int bytesPerLine = 0;  ///< row stride; 0 means tightly packed
};

/// Decodes one buffer. For Mono, `right` is left empty. 12/16-bit views come out as CV_16U,
/// everything else as CV_8U grey (MJPEG: BGR). Errors name the format and the size mismatch.
Status decodeFrame(const std::uint8_t* data, std::size_t size, const BufferFormat& format, StereoLayout layout,
                   bool swapViews, cv::Mat& left, cv::Mat& right);

}  // namespace parallax::capture::v4l2
