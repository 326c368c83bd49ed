#pragma once
/// Shared by the fuzz targets: a per-process scratch folder for readers that take a path, and splitting one
/// input into several files.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <unistd.h>
#include <vector>

namespace parallax::fuzz {

inline std::string scratch() {
    static const std::string dir = [] {
        std::string d = "/tmp/parallax-fuzz-" + std::to_string(::getpid());
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

inline std::string writeFile(const std::string& name, std::string_view bytes) {
    const std::string path = scratch() + "/" + name;
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
}

/// Splits on "\n----\n" into at most n parts (missing parts are empty).
inline std::vector<std::string_view> split(std::string_view all, std::size_t n) {
    std::vector<std::string_view> parts;
    while (parts.size() + 1 < n) {
        const auto at = all.find("\n----\n");
        if (at == std::string_view::npos) break;
        parts.push_back(all.substr(0, at));
        all.remove_prefix(at + 6);
    }
    parts.push_back(all);
    parts.resize(n);
    return parts;
}

}  // namespace parallax::fuzz
