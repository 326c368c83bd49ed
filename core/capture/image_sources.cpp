#include "capture/image_sources.hpp"

#include <glob.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <unordered_map>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/image_header.hpp"
#include "base/text_file.hpp"
#include "base/strings.hpp"

namespace parallax::capture {
namespace fs = std::filesystem;

namespace {
bool isImageFile(const fs::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    static const std::vector<std::string> kExt = {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".pnm", ".bmp", ".tif", ".tiff", ".webp"};
    return std::find(kExt.begin(), kExt.end(), ext) != kExt.end();
}
}  // namespace

Result<std::vector<std::string>> listImages(const std::string& spec) {
    std::vector<std::string> files;
    std::error_code ec;
    if (fs::is_directory(spec, ec)) {
        for (const auto& entry : fs::directory_iterator(spec, ec))
            if (entry.is_regular_file() && isImageFile(entry.path())) files.push_back(entry.path().string());
        if (ec) return Status::error(spec + ": cannot list folder: " + ec.message());
        if (files.empty()) return Status::error(spec + ": folder holds no images (png, jpg, pgm, ppm, bmp, tif)");
    } else if (spec.find_first_of("*?[") != std::string::npos) {
        glob_t g{};
        const int rc = ::glob(spec.c_str(), 0, nullptr, &g);
        if (rc == 0)
            for (std::size_t i = 0; i < g.gl_pathc; ++i) files.emplace_back(g.gl_pathv[i]);
        globfree(&g);
        if (files.empty()) return Status::error(spec + ": pattern matches no files");
    } else {
        return Status::error(spec + ": no such folder (give a folder or a glob pattern such as dir/*.png)");
    }
    std::sort(files.begin(), files.end(), text::naturalLess);
    return files;
}

Result<cv::Mat> readImage(const std::string& path) {
    auto decoded = decodeImageFile(path, cv::IMREAD_UNCHANGED);
    if (!decoded) return decoded.status();
    cv::Mat img = std::move(*decoded);
    if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);  // alpha carries no stereo information
    return img;
}

Result<std::unique_ptr<ImageSequenceSource>> ImageSequenceSource::create(std::vector<std::string> left,
                                                                         std::vector<std::string> right, SourceInfo info) {
    if (left.empty() || right.empty()) return Status::error(info.uri + ": no images");
    if (left.size() != right.size())
        return Status::error(info.uri + ": " + std::to_string(left.size()) + " left images but " +
                             std::to_string(right.size()) + " right images");
    auto first = readImage(left.front());
    if (!first) return first.status();
    // A pair whose views differ in size is refused at open (info, the GUI's Open dialog), not first at the frame.
    // The header says it without decoding; a format without a readable header is checked when the frame is read.
    if (const auto rightSize = imageHeaderSize(right.front()); rightSize && *rightSize != first->size())
        return Status::error(right.front() + ": size " + std::to_string(rightSize->width) + "x" +
                             std::to_string(rightSize->height) + " differs from left image " + left.front() + " (" +
                             std::to_string(first->cols) + "x" + std::to_string(first->rows) + ")");
    std::unique_ptr<ImageSequenceSource> s(new ImageSequenceSource);
    info.size = first->size();
    info.frameCount = static_cast<std::int64_t>(left.size());
    info.seekable = true;
    s->m_left = std::move(left);
    s->m_right = std::move(right);
    s->m_info = std::move(info);
    return s;
}

Result<std::optional<StereoFrame>> ImageSequenceSource::read() {
    if (m_next >= static_cast<std::int64_t>(m_left.size())) return std::optional<StereoFrame>{};
    // Advance first: a bad frame is reported once and the caller may go on with the next one.
    const auto i = static_cast<std::size_t>(m_next++);
    auto l = readImage(m_left[i]);
    if (!l) return l.status();
    auto r = readImage(m_right[i]);
    if (!r) return r.status();
    if (l->size() != r->size())
        return Status::error(m_right[i] + ": size " + std::to_string(r->cols) + "x" + std::to_string(r->rows) +
                             " differs from left image " + m_left[i] + " (" + std::to_string(l->cols) + "x" +
                             std::to_string(l->rows) + ")");
    if (l->size() != m_info.size)
        return Status::error(m_left[i] + ": size " + std::to_string(l->cols) + "x" + std::to_string(l->rows) +
                             " differs from the first frame (" + std::to_string(m_info.size.width) + "x" +
                             std::to_string(m_info.size.height) + ")");
    StereoFrame f;
    f.left = std::move(*l);
    f.right = std::move(*r);
    f.index = static_cast<std::int64_t>(i);
    f.timestampS = !m_times.empty() ? m_times[i] : m_info.fps > 0 ? static_cast<double>(i) / m_info.fps : 0.0;
    return std::optional<StereoFrame>(std::move(f));
}

void ImageSequenceSource::useTimes(std::vector<double> times) {
    // The rate the times give (what `info`, the look-ahead's defaults and the desk app's pacing read), not ?fps=.
    if (times.size() >= 2 && times.back() > times.front())
        m_info.fps = static_cast<double>(times.size() - 1) / (times.back() - times.front());
    m_times = std::move(times);
}

Status ImageSequenceSource::loadTimestamps(const std::string& csvPath) {
    if (Status s = checkReadableFile(csvPath, "frame timestamps file"); !s) return s;
    std::ifstream in(csvPath);
    if (!in) return Status::error(csvPath + ": cannot open the frame timestamps");
    std::vector<double> times;
    std::string line;
    int lineNo = 0;
    if (std::getline(in, line) && line.rfind("#timestamp", 0) == 0) return loadEurocTimestamps(csvPath, in);
    in.clear();
    in.seekg(0);
    while (std::getline(in, line)) {
        ++lineNo;
        if (lineNo == 1 && line.rfind("frame", 0) == 0) continue;  // header
        if (line.empty()) continue;
        const auto fields = text::split(line, ',');
        char* end = nullptr;
        const double t = fields.size() >= 2 ? std::strtod(fields[1].c_str(), &end) : 0.0;
        if (fields.size() < 2 || end == fields[1].c_str() || !std::isfinite(t) ||
            std::atoll(fields[0].c_str()) != static_cast<long long>(times.size()) || (!times.empty() && t < times.back()))
            return Status::error(csvPath + ":" + std::to_string(lineNo) + ": expected 'frame,time_s' with frame " +
                                 std::to_string(times.size()) + " and a time not before the previous one, got '" + line + "'");
        times.push_back(t);
    }
    if (times.size() != m_left.size())
        return Status::error(csvPath + ": " + std::to_string(times.size()) + " timestamps for " + std::to_string(m_left.size()) + " image pairs");
    useTimes(std::move(times));
    return Status::ok();
}

Status ImageSequenceSource::loadEurocTimestamps(const std::string& csvPath, std::istream& rows) {
    // EuRoC's camN/data.csv: "timestamp [ns],filename" per image, of the whole recording; the images given may be
    // a stretch of it. Each left image takes its file's row; times count from the file's earliest row.
    struct Row {
        long long ns;
        int line;
    };
    std::unordered_map<std::string, Row> byFile;
    long long earliest = std::numeric_limits<long long>::max();
    std::string line;
    int lineNo = 1;
    while (std::getline(rows, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        const auto fields = text::split(line, ',');
        const std::string stamp = fields.size() == 2 ? text::trim(fields[0]) : std::string(), file = fields.size() == 2 ? text::trim(fields[1]) : std::string();
        char* end = nullptr;
        errno = 0;
        const long long ns = std::strtoll(stamp.c_str(), &end, 10);
        if (stamp.empty() || file.empty() || *end != '\0' || errno == ERANGE || ns < 0)
            return Status::error(csvPath + ":" + std::to_string(lineNo) + ": expected 'timestamp [ns],filename' (EuRoC), got '" + line + "'");
        if (const auto [it, added] = byFile.try_emplace(file, Row{ns, lineNo}); !added)
            return Status::error(csvPath + ":" + std::to_string(lineNo) + ": " + file + " again (first on line " + std::to_string(it->second.line) + ")");
        earliest = std::min(earliest, ns);
    }
    std::vector<double> times;
    for (const std::string& left : m_left) {
        const std::string name = std::filesystem::path(left).filename().string();
        const auto it = byFile.find(name);
        if (it == byFile.end()) return Status::error(csvPath + ": no row for " + name + " (the left images must be the file's)");
        const double t = static_cast<double>(it->second.ns - earliest) * 1e-9;
        if (!times.empty() && t < times.back())
            return Status::error(csvPath + ": " + name + " is earlier than the image before it in the sequence");
        times.push_back(t);
    }
    useTimes(std::move(times));
    return Status::ok();
}

Status ImageSequenceSource::seek(std::int64_t index) {
    if (index < 0 || index >= static_cast<std::int64_t>(m_left.size()))
        return Status::error(m_info.uri + ": frame " + std::to_string(index) + " is outside 0.." +
                             std::to_string(m_left.size() - 1));
    m_next = index;
    return Status::ok();
}

Status StereoSource::seek(std::int64_t) { return Status::error(info().uri + ": this source cannot seek"); }

}  // namespace parallax::capture
