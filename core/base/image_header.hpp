#pragma once
/// The size an image file declares in its header, read without decoding it: a 100000x100000 PNG is refused
/// from its first 24 bytes instead of after a 30 GB allocation.
#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "base/status.hpp"

namespace parallax {

/// Largest image side accepted anywhere (calibrations, sources): 16384 px, beyond any stereo camera.
inline constexpr int kMaxImageSide = 16384;

/// Width and height from a PNG, JPEG, PNM (PBM/PGM/PPM) or BMP header; nullopt for another format or a
/// header too short to say (the decoder then has the last word).
std::optional<cv::Size> imageHeaderSize(const std::string& path);

/// The one way image files are decoded (sources, ground truth, masks, chessboards): a clear error naming the
/// file for a missing file, a folder, device or pipe (which would block), a header beyond kMaxImageSide (refused
/// before decoding), an allocation failure, or bytes that do not decode. flags: cv::IMREAD_*.
Result<cv::Mat> decodeImageFile(const std::string& path, int flags, const std::string& what = "image");

}  // namespace parallax
