#include "support/test_support.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core/utility.hpp>

namespace parallax::test {
namespace fs = std::filesystem;

namespace {
/// PARALLAX_OPENCV_THREADS=1 keeps OpenCV's own loops on the calling thread: the ThreadSanitizer run uses
/// it because OpenCV's TBB workers are not instrumented (see tests/sanitizers/tsan.supp).
const bool kOpenCvThreadsSet = [] {
    if (const char* n = std::getenv("PARALLAX_OPENCV_THREADS"); n && *n) cv::setNumThreads(std::atoi(n));
    return true;
}();
}  // namespace

std::string sharedData() {
    std::error_code ec;
    return fs::is_directory(PARALLAX_SHARED_DATA, ec) ? std::string(PARALLAX_SHARED_DATA) : std::string();
}

std::string sharedFile(const std::string& relative) {
    const std::string root = sharedData();
    if (root.empty()) return {};
    const fs::path p = fs::path(root) / relative;
    std::error_code ec;
    return fs::exists(p, ec) ? p.string() : std::string();
}

int freeLoopbackUdpPort() {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    const bool ok = fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
    if (fd >= 0) ::close(fd);
    return ok ? ntohs(a.sin_port) : -1;
}

std::string scratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "scratch";
    for (char& c : name)
        if (c == '/') c = '_';
    const fs::path dir = fs::path(PARALLAX_TEST_TMP) / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

namespace {

/// The largest disparity at or above minDisparity, and the count, of the pixels in columns [u1, u2) that `counts`.
template <class Counts>
NearestSurface nearestWhere(const cv::Mat& disparity, int u1, int u2, double minDisparity, Counts counts) {
    NearestSurface out;
    for (int y = 0; y < disparity.rows; ++y)
        for (int x = std::max(0, u1); x < std::min(disparity.cols, u2); ++x)
            if (counts(y, x) && disparity.at<float>(y, x) >= minDisparity) {
                out.disparity = std::max(out.disparity, disparity.at<float>(y, x));
                ++out.pixels;
            }
    return out;
}

}  // namespace

NearestSurface nearestObstacle(const cv::Mat& disparity, const cv::Mat& objectId, int u1, int u2, double minDisparity) {
    return nearestWhere(disparity, u1, u2, minDisparity, [&](int y, int x) { return objectId.at<int>(y, x) > 0; });
}

NearestSurface nearestOfClass(const cv::Mat& disparity, const cv::Mat& truthClass, int truthClassValue, int u1, int u2, double minDisparity) {
    return nearestWhere(disparity, u1, u2, minDisparity, [&](int y, int x) { return truthClass.at<std::uint8_t>(y, x) == truthClassValue; });
}

}  // namespace parallax::test
