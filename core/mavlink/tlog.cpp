#include "mavlink/tlog.hpp"

#include <fstream>
#include <iterator>

namespace parallax::mavlink {

Result<std::vector<TlogRecord>> readTlog(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status::error(path + ": cannot read");
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<TlogRecord> records;
    std::size_t at = 0;
    auto refuse = [&](const std::string& why) { return Status::error(path + ": byte " + std::to_string(at) + ": " + why); };
    while (at < bytes.size()) {
        if (at + 8 + 3 > bytes.size()) return refuse("the file ends inside a record (a cut recording?)");
        TlogRecord r;
        for (int i = 0; i < 8; ++i) r.unixTimeUs = (r.unixTimeUs << 8) | bytes[at + static_cast<std::size_t>(i)];
        const std::size_t start = at + 8;
        std::size_t length = 0;
        if (bytes[start] == 0xFD) length = 10 + bytes[start + 1] + 2 + ((bytes[start + 2] & 0x01) ? 13 : 0);  // v2, signed: +13
        else if (bytes[start] == 0xFE) length = 6 + bytes[start + 1] + 2;                                   // v1
        else return refuse("no MAVLink frame after the time stamp: not a .tlog file");
        if (start + length > bytes.size()) return refuse("the file ends inside a record (a cut recording?)");
        r.frame.assign(bytes.begin() + static_cast<std::ptrdiff_t>(start), bytes.begin() + static_cast<std::ptrdiff_t>(start + length));
        records.push_back(std::move(r));
        at = start + length;
    }
    return records;
}

}  // namespace parallax::mavlink
