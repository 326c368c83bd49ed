#pragma once
/// The one way small input files are read (configs, calibrations, CSV tracks, manifests, image lists): what is
/// not a regular file is refused before it is opened (a FIFO would block the open for ever, /dev/zero never
/// ends), and so is a file larger than any such file is (64 MB), each with an error that names the file.
#include <cstddef>
#include <string>

#include "base/status.hpp"

namespace parallax {

inline constexpr std::size_t kMaxTextFileBytes = std::size_t{64} << 20;

/// `what` names the kind of file in messages ("config file", "calibration").
Status checkReadableFile(const std::string& path, const std::string& what, std::size_t maxBytes = kMaxTextFileBytes);
Result<std::string> readTextFile(const std::string& path, const std::string& what, std::size_t maxBytes = kMaxTextFileBytes);

}  // namespace parallax
