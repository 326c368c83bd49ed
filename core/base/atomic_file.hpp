#pragma once
/// Crash-safe file writes: the bytes go to a temporary file beside PATH with a name of its own
/// (".NAME.parallax-XXXXXX", made by mkstemp, so it never collides with a user's file), are fsync'ed, then
/// renamed over PATH (and the folder is synced), so a crash or kill at any moment leaves either the old
/// file or the new one, never a truncated one. A failed write removes its temporary file.
#include <string>
#include <string_view>

#include "base/status.hpp"

namespace parallax {

Status writeFileAtomically(const std::string& path, std::string_view bytes);
/// What writeFileAtomically would refuse, checked before the work whose result it is to write (a report after a
/// long eval): a folder, a missing or unwritable folder for a new or regular file, an unwritable device or pipe.
Status checkWritableDestination(const std::string& path);
/// fsync of an existing file or folder (e.g. after writing several files into a temporary folder).
Status syncPath(const std::string& path, bool directory);
/// A new, empty folder beside `path` (same parent, hidden unique name ".NAME.parallax-XXXXXX"): where a
/// folder that is to replace `path` in one rename is assembled.
Result<std::string> makeTemporaryFolderBeside(const std::string& path);
/// `path` without trailing slashes ("out/" -> "out"; "/" stays "/").
std::string withoutTrailingSlashes(std::string path);

}  // namespace parallax
