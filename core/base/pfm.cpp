#include "base/pfm.hpp"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

namespace parallax {

Status writePfm(const std::string& path, const cv::Mat& image) {
    if (image.type() != CV_32FC1) return Status::error(path + ": PFM writer needs a single-channel float image");
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) return Status::error(path + ": cannot create file");
    const bool little = std::endian::native == std::endian::little;
    out << "Pf\n" << image.cols << " " << image.rows << "\n" << (little ? "-1.0" : "1.0") << "\n";
    for (int y = image.rows - 1; y >= 0; --y)
        out.write(reinterpret_cast<const char*>(image.ptr<float>(y)), static_cast<std::streamsize>(image.cols * sizeof(float)));
    if (!out) return Status::error(path + ": write failed");
    return Status::ok();
}

Result<cv::Mat> readPfm(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status::error(path + ": cannot open PFM file");
    std::string magic;
    long long w = 0, h = 0;
    double scale = 0;
    in >> magic >> w >> h >> scale;
    if (!in || (magic != "Pf" && magic != "PF")) return Status::error(path + ": not a PFM file (bad header)");
    if (magic == "PF") return Status::error(path + ": colour PFM is not a disparity map (expected 'Pf')");
    if (w <= 0 || h <= 0 || w > 65536 || h > 65536 || scale == 0)
        return Status::error(path + ": PFM header has an invalid size or scale");
    in.get();  // the single whitespace byte after the scale
    cv::Mat img(static_cast<int>(h), static_cast<int>(w), CV_32FC1);
    const bool fileLittle = scale < 0;
    const bool swap = fileLittle != (std::endian::native == std::endian::little);
    for (int y = img.rows - 1; y >= 0; --y) {
        in.read(reinterpret_cast<char*>(img.ptr<float>(y)), static_cast<std::streamsize>(w * sizeof(float)));
        if (!in) return Status::error(path + ": PFM file is truncated (" + std::to_string(img.rows - y) + " of " + std::to_string(h) + " rows)");
        if (swap) {
            auto* p = img.ptr<std::uint32_t>(y);
            for (long long x = 0; x < w; ++x) p[x] = __builtin_bswap32(p[x]);
        }
    }
    return img;
}

}  // namespace parallax
