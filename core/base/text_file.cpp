#include "base/text_file.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace parallax {

Status checkReadableFile(const std::string& path, const std::string& what, std::size_t maxBytes) {
    std::error_code ec;
    const auto state = std::filesystem::status(path, ec);
    if (state.type() == std::filesystem::file_type::not_found) return Status::error(path + ": no such " + what);
    if (state.type() != std::filesystem::file_type::regular)
        return Status::error(path + ": not a regular file (a folder, device or pipe is not a " + what + ")");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return Status::error(path + ": cannot read the " + what + ": " + ec.message());
    if (size > maxBytes)
        return Status::error(path + ": " + std::to_string(size) + " bytes is far larger than a " + what + " (at most " + std::to_string(maxBytes) +
                             ")");
    return Status::ok();
}

Result<std::string> readTextFile(const std::string& path, const std::string& what, std::size_t maxBytes) {
    if (Status s = checkReadableFile(path, what, maxBytes); !s) return s;
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status::error(path + ": cannot open the " + what);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

}  // namespace parallax
