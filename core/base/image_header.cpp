#include "base/image_header.hpp"

#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace parallax {
namespace {

std::uint32_t bigEndian(const unsigned char* p, int bytes) {
    std::uint32_t v = 0;
    for (int i = 0; i < bytes; ++i) v = v << 8 | p[i];
    return v;
}

std::int64_t littleEndian32(const unsigned char* p) {
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
                                     static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24);
}

std::optional<cv::Size> sizeOf(std::int64_t w, std::int64_t h) {
    // Sides beyond int are reported as the largest int: still refused by any cap, never wrapped.
    auto clampSide = [](std::int64_t v) { return static_cast<int>(std::min<std::int64_t>(std::llabs(v), 0x7fffffff)); };
    return cv::Size(clampSide(w), clampSide(h));
}

/// JPEG: the first start-of-frame segment (SOF0..SOF15 but DHT, JPG and DAC) holds height and width.
std::optional<cv::Size> jpegSize(std::ifstream& in) {
    unsigned char b[9];
    while (in.read(reinterpret_cast<char*>(b), 4)) {
        if (b[0] != 0xFF) return std::nullopt;
        const int marker = b[1];
        const std::uint32_t length = bigEndian(b + 2, 2);
        if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
            if (!in.read(reinterpret_cast<char*>(b), 5)) return std::nullopt;
            return sizeOf(bigEndian(b + 3, 2), bigEndian(b + 1, 2));
        }
        if (length < 2) return std::nullopt;
        in.seekg(length - 2, std::ios::cur);
    }
    return std::nullopt;
}

/// PNM: "P1".."P6", then width and height as text, with '#' comments between the fields.
std::optional<cv::Size> pnmSize(std::ifstream& in) {
    std::int64_t fields[2] = {0, 0};
    for (auto& field : fields) {
        int c = in.get();
        while (c != EOF && (std::isspace(c) || c == '#')) {
            if (c == '#')
                while (c != EOF && c != '\n') c = in.get();
            c = in.get();
        }
        if (c == EOF || !std::isdigit(c)) return std::nullopt;
        while (c != EOF && std::isdigit(c)) {
            field = std::min<std::int64_t>(field * 10 + (c - '0'), 0x7fffffff);
            c = in.get();
        }
    }
    return sizeOf(fields[0], fields[1]);
}

}  // namespace

std::optional<cv::Size> imageHeaderSize(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char h[26] = {};
    if (!in.read(reinterpret_cast<char*>(h), 2)) return std::nullopt;
    if (h[0] == 0xFF && h[1] == 0xD8) return jpegSize(in);
    if (h[0] == 'P' && h[1] >= '1' && h[1] <= '6') return pnmSize(in);
    if (!in.read(reinterpret_cast<char*>(h + 2), 24)) return std::nullopt;
    static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    if (std::equal(kPng, kPng + 8, h) && std::equal(h + 12, h + 16, "IHDR")) return sizeOf(bigEndian(h + 16, 4), bigEndian(h + 20, 4));
    if (h[0] == 'B' && h[1] == 'M') return sizeOf(littleEndian32(h + 18), littleEndian32(h + 22));
    return std::nullopt;
}

Result<cv::Mat> decodeImageFile(const std::string& path, int flags, const std::string& what) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return Status::error(path + ": no such file");
    if (!std::filesystem::is_regular_file(path, ec))
        return Status::error(path + ": not a regular file (a folder, device or pipe is not an " + what + ")");
    if (const auto size = imageHeaderSize(path); size && (size->width > kMaxImageSide || size->height > kMaxImageSide))
        return Status::error(path + ": " + what + " " + std::to_string(size->width) + "x" + std::to_string(size->height) +
                             " is beyond any stereo camera (at most " + std::to_string(kMaxImageSide) + " px per side); not decoded");
    cv::Mat img;
    try {
        img = cv::imread(path, flags);
    } catch (const cv::Exception& e) {
        return Status::error(path + ": cannot decode " + what + ": " + e.what());
    } catch (const std::bad_alloc&) {
        return Status::error(path + ": not enough memory to decode the " + what);
    }
    if (img.empty()) return Status::error(path + ": cannot decode " + what + " (unreadable, truncated or not an image)");
    return img;
}

}  // namespace parallax
