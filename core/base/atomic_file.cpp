#include "base/atomic_file.hpp"

#include <fcntl.h>
#include <stdlib.h>  // mkstemp, mkdtemp
#include <sys/stat.h>  // fchmod
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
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

namespace {

/// Writes all of `bytes` to fd; the reason on failure.
std::string writeAll(int fd, std::string_view bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            return std::strerror(errno);
        }
        done += static_cast<std::size_t>(n);
    }
    return {};
}

/// The process's umask, read without changing it (umask(2) sets while it reads, which races with other threads).
mode_t currentUmask() {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    mode_t mask = 022;
    if (!f) return mask;
    char line[256];
    while (std::fgets(line, sizeof line, f))
        if (std::strncmp(line, "Umask:", 6) == 0) {
            mask = static_cast<mode_t>(std::strtoul(line + 6, nullptr, 8));
            break;
        }
    std::fclose(f);
    return mask;
}

/// /dev/null, /dev/stdout, a pipe: written to as they are (replacing them by a file would break them).
bool writtenInPlace(fs::file_type type) {
    return type == fs::file_type::character || type == fs::file_type::fifo || type == fs::file_type::socket;
}

}  // namespace

Status checkWritableDestination(const std::string& path) {
    std::error_code ec;
    const auto state = fs::status(path, ec);
    if (state.type() == fs::file_type::directory) return Status::error(path + ": is a folder; give a file name");
    if (writtenInPlace(state.type()))
        return ::access(path.c_str(), W_OK) == 0 ? Status::ok() : Status::error(path + ": cannot write: " + std::strerror(errno));
    if (state.type() != fs::file_type::not_found && state.type() != fs::file_type::regular)
        return Status::error(path + ": not a regular file");
    // A new or replaced file is made beside it and renamed over it: its folder must exist and take new files.
    const fs::path folder = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
    if (!fs::is_directory(folder, ec)) return Status::error(path + ": the folder " + folder.string() + " does not exist");
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        return Status::error(path + ": cannot write into the folder " + folder.string());
    return Status::ok();
}

Status writeFileAtomically(const std::string& path, std::string_view bytes) {
    std::error_code ec;
    const auto state = fs::status(path, ec);
    if (state.type() == fs::file_type::directory) return Status::error(path + ": is a folder, not a file; nothing was written");
    if (writtenInPlace(state.type())) {
        const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
        if (fd < 0) return Status::error(path + ": cannot write: " + std::strerror(errno));
        const std::string why = writeAll(fd, bytes);
        ::close(fd);
        return why.empty() ? Status::ok() : Status::error(path + ": write failed: " + why);
    }
    if (state.type() != fs::file_type::not_found && state.type() != fs::file_type::regular)
        return Status::error(path + ": not a regular file; nothing was written");
    // The new file gets the old one's permissions, or a new file's (0666 less the umask).
    const mode_t mode = state.type() == fs::file_type::regular ? static_cast<mode_t>(state.permissions()) & 07777 : 0666 & ~currentUmask();
    std::string tmp = temporaryTemplate(path);
    const int fd = ::mkstemp(tmp.data());
    if (fd < 0) return Status::error(path + ": cannot write (cannot create a file in its folder): " + std::strerror(errno));
    auto abandon = [&](const std::string& why) {
        ::unlink(tmp.c_str());
        return Status::error(path + ": " + why + "; nothing was written");
    };
    if (const std::string why = writeAll(fd, bytes); !why.empty()) {
        ::close(fd);
        return abandon("write failed: " + why);
    }
    // mkstemp makes the file 0600; the result gets the permissions the file had, or a new file's.
    if (::fchmod(fd, mode) != 0 || ::fsync(fd) != 0) {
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
