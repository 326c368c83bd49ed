// Fuzz target: the V4L2 frame decoders (GREY, Y16 as Tara interleaved, YUYV, MJPEG, Y8I, Y12I, Y16I) on
// buffers of any size with any claimed geometry. Header: format, layout, swap, width, height, stride.
#include <cstdlib>
#include <cstring>

#include "capture/v4l2/decode.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace parallax::capture::v4l2;
    if (size < 8) return 0;
    static const std::uint32_t formats[] = {kGrey, kY16, kYuyv, kMjpeg, kY8I, kY12I, kY16I, fourcc('B', 'A', 'D', '!')};
    BufferFormat f;
    f.fourcc = formats[data[0] % 8];
    const auto layout = static_cast<StereoLayout>(data[1] % 3);
    const bool swap = data[1] & 0x80;
    f.width = (data[2] | data[3] << 8) % 2049 - 1;   // -1 .. 2047
    f.height = (data[4] | data[5] << 8) % 2049 - 1;
    f.bytesPerLine = (data[6] | data[7] << 8) % 8193 - 1;
    cv::Mat left, right;
    const auto s = decodeFrame(data + 8, size - 8, f, layout, swap, left, right);
    if (s && left.empty()) std::abort();  // success must deliver a view
    return 0;
}
