#pragma once
/// Crash-safe file writes: the bytes go to PATH.tmp, are fsync'ed, then renamed over PATH (and the folder is
/// synced), so a crash or kill at any moment leaves either the old file or the new one, never a truncated one.
#include <string>
#include <string_view>

#include "base/status.hpp"

namespace parallax {

Status writeFileAtomically(const std::string& path, std::string_view bytes);
/// fsync of an existing file or folder (e.g. after writing several files into a temporary folder).
Status syncPath(const std::string& path, bool directory);

}  // namespace parallax
