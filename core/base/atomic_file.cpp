#include "base/atomic_file.hpp"

#include <fcntl.h>
#include <stdlib.h>  // mkstemp, mkdtemp
#include <sys/stat.h>  // fchmod
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace parallax {
namespace fs = std::filesystem;
namespace {

/// "DIR/.NAME.parallax-XXXXXX" for mkstemp/mkdtemp.
std::string temporaryTemplate(const std::string& path) {
    const fs::path p(withoutTrailingSlashes(path));
    const fs::path parent = p.parent_path();
    return (parent / ("." + p.filename().string() + ".parallax-XXXXXX")).string();
}

}  // namespace

std::string withoutTrailingSlashes(std::string path) {
    while (path.size() > 1 && path.back() == '/') path.pop_back();
    return path;
}

Status syncPath(const std::string& path, bool directory) {
    const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
    if (fd < 0) return Status::error(path + ": cannot open to sync: " + std::strerror(errno));
    const int rc = ::fsync(fd);
    ::close(fd);
    return rc == 0 ? Status::ok() : Status::error(path + ": fsync failed: " + std::strerror(errno));
}

Result<std::string> makeTemporaryFolderBeside(const std::string& path) {
    std::string name = temporaryTemplate(path);
    if (::mkdtemp(name.data()) == nullptr)
        return Status::error(path + ": cannot create a temporary folder beside it: " + std::strerror(errno));
    return name;
}

Status writeFileAtomically(const std::string& path, std::string_view bytes) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return Status::error(path + ": is a folder, not a file; nothing was written");
    std::string tmp = temporaryTemplate(path);
    const int fd = ::mkstemp(tmp.data());
    if (fd < 0) return Status::error(path + ": cannot write (cannot create a file in its folder): " + std::strerror(errno));
    auto abandon = [&](const std::string& why) {
        ::unlink(tmp.c_str());
        return Status::error(path + ": " + why + "; nothing was written");
    };
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            const std::string why = std::strerror(errno);
            ::close(fd);
            return abandon("write failed: " + why);
        }
        done += static_cast<std::size_t>(n);
    }
    // mkstemp makes the file 0600; the result is an ordinary user file.
    if (::fchmod(fd, 0644) != 0 || ::fsync(fd) != 0) {
        const std::string why = std::strerror(errno);
        ::close(fd);
        return abandon("cannot flush to disk: " + why);
    }
    if (::close(fd) != 0) return abandon(std::string("cannot flush to disk: ") + std::strerror(errno));
    if (std::rename(tmp.c_str(), path.c_str()) != 0) return abandon(std::string("cannot replace the file: ") + std::strerror(errno));
    const fs::path parent = fs::path(path).parent_path();
    return syncPath(parent.empty() ? "." : parent.string(), true);
}

}  // namespace parallax
