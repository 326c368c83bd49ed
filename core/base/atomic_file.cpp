#include "base/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace parallax {

Status syncPath(const std::string& path, bool directory) {
    const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
    if (fd < 0) return Status::error(path + ": cannot open to sync: " + std::strerror(errno));
    const int rc = ::fsync(fd);
    ::close(fd);
    return rc == 0 ? Status::ok() : Status::error(path + ": fsync failed: " + std::strerror(errno));
}

Status writeFileAtomically(const std::string& path, std::string_view bytes) {
    const std::string tmp = path + ".tmp";
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return Status::error(path + ": cannot write (cannot create " + tmp + "): " + std::strerror(errno));
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            const std::string why = std::strerror(errno);
            ::close(fd);
            return Status::error(path + ": write failed: " + why);
        }
        done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0) return Status::error(path + ": cannot flush " + tmp + " to disk");
    if (std::rename(tmp.c_str(), path.c_str()) != 0) return Status::error(path + ": cannot replace the file: " + std::strerror(errno));
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    return syncPath(parent.empty() ? "." : parent.string(), true);
}

}  // namespace parallax
