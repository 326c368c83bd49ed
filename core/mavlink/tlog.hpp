#pragma once
/// .tlog files (QGroundControl, MAVProxy, `parallax-cli fly --record-mavlink`): each MAVLink frame preceded by its
/// 64-bit big-endian UNIX time in microseconds.
#include <cstdint>
#include <string>
#include <vector>

#include "base/status.hpp"

namespace parallax::mavlink {

struct TlogRecord {
    std::uint64_t unixTimeUs = 0;
    std::vector<std::uint8_t> frame;  ///< one whole MAVLink 1 or 2 frame, as it went over the wire
};

/// Reads every record. A file that is not a tlog (no frame start after a time stamp) or that ends inside a
/// record is refused, naming the file and the byte offset; a trailing part of a record (a recording cut by a
/// power loss) is reported the same way, so nothing is silently dropped.
Result<std::vector<TlogRecord>> readTlog(const std::string& path);

}  // namespace parallax::mavlink
