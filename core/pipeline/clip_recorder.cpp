#include "pipeline/clip_recorder.hpp"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "base/strings.hpp"
#include "config/config_io.hpp"

namespace parallax::pipeline {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kQueueFrames = 32;  // about a second of a live camera

std::string utcNow() {
    const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&t, &tm);
    std::ostringstream s;
    s << std::put_time(&tm, "%Y-%m-%dT%H:%M:%SZ");
    return s.str();
}

}  // namespace

ClipRecorder::ClipRecorder(std::string dir, RecordingSetup setup)
    : m_dir(std::move(dir)), m_setup(std::move(setup)), m_queue(kQueueFrames, BoundedQueue<Item>::WhenFull::Wait) {}

Result<std::unique_ptr<ClipRecorder>> ClipRecorder::start(const std::string& dir, const RecordingSetup& setup) {
    std::error_code ec;
    if (fs::exists(fs::path(dir) / "clip.json", ec))
        return Status::error(dir + ": already holds a clip; record into a new folder");
    fs::create_directories(fs::path(dir) / "left", ec);
    if (!ec) fs::create_directories(fs::path(dir) / "right", ec);
    if (ec) return Status::error(dir + ": cannot create the recording folder: " + ec.message());
    if (Status s = calib::saveCalibration(setup.calibration, (fs::path(dir) / "calibration.yaml").string()); !s) return s;
    if (Status s = config::saveConfigFile(setup.config, (fs::path(dir) / "config.yaml").string()); !s) return s;
    std::unique_ptr<ClipRecorder> r(new ClipRecorder(dir, setup));
    r->m_frames.open(fs::path(dir) / "frames.csv");
    if (!r->m_frames) return Status::error(dir + "/frames.csv: cannot write");
    r->m_frames << "frame,time_s,source_frame\n";
    r->m_startedUtc = utcNow();
    r->m_writer = std::thread([p = r.get()] { p->writeLoop(); });
    return r;
}

ClipRecorder::~ClipRecorder() { (void)finish(); }  // a destructor cannot report: callers who care call finish()

void ClipRecorder::add(const StereoFrame& frame, const SensorInputs& inputs) {
    // Deep copies: sources may reuse their buffers for the next frame.
    Item item{{frame.left.clone(), frame.right.clone(), frame.timestampS, frame.index}, inputs};
    if (m_queue.push(std::move(item))) ++m_queued;
}

void ClipRecorder::writeLoop() {
    while (auto item = m_queue.pop()) {
        const Status s = writeItem(*item);
        std::lock_guard lock(m_mutex);
        if (!s && m_error.isOk()) m_error = s;
    }
}

Status ClipRecorder::writeItem(const Item& item) {
    const std::int64_t i = m_written;
    double t = 0;
    {
        std::lock_guard lock(m_mutex);
        if (i == 0) {
            m_firstTimeS = item.frame.timestampS;
            m_size = item.frame.left.size();
        } else if (item.frame.timestampS + m_offsetS < m_lastTimeS) {
            // The source went back in time (a clip looped or was sought): keep the recording's clock
            // running, one mean frame interval after the previous frame.
            const double interval = i > 1 ? (m_lastTimeS - m_firstTimeS) / static_cast<double>(i - 1) : 0.1;
            m_offsetS = m_lastTimeS + interval - item.frame.timestampS;
        }
        m_lastTimeS = item.frame.timestampS + m_offsetS;
        t = m_lastTimeS - m_firstTimeS;
    }
    const std::vector<int> fastPng = {cv::IMWRITE_PNG_COMPRESSION, 1};  // lossless at any level; 1 keeps up with a camera
    for (const auto& [view, image] : {std::pair{"left", &item.frame.left}, std::pair{"right", &item.frame.right}}) {
        const std::string path = (fs::path(m_dir) / view / (text::frameStem(i) + ".png")).string();
        bool ok = false;
        try {
            ok = cv::imwrite(path, *image, fastPng);
        } catch (const cv::Exception& e) {
            return Status::error(path + ": cannot write: " + e.what());
        }
        if (!ok) return Status::error(path + ": cannot write (disk full or not permitted?)");
    }
    m_frames << i << ',' << std::setprecision(9) << t << ',' << item.frame.index << '\n';
    if (item.inputs.hasSpeed) {
        if (!m_telemetry.is_open()) {
            m_telemetry.open(fs::path(m_dir) / "telemetry.csv");
            m_telemetry << "time_s,speed_mps\n";
        }
        m_telemetry << std::setprecision(9) << t << ',' << item.inputs.speedMps << '\n';
    }
    for (const auto& r : item.inputs.ranges) {
        if (!m_range.is_open()) {
            m_range.open(fs::path(m_dir) / "range.csv");
            m_range << "time_s,sensor_id,distance_m\n";
        }
        m_range << std::setprecision(9) << t - r.ageS << ',' << r.sensor << ',' << r.distanceM << '\n';
    }
    if (!m_frames) return Status::error(m_dir + "/frames.csv: write failed");
    ++m_written;
    return Status::ok();
}

Status ClipRecorder::finish() {
    {
        std::lock_guard lock(m_mutex);
        if (m_finished) return m_error;
        m_finished = true;
    }
    m_queue.close();
    if (m_writer.joinable()) m_writer.join();
    m_frames.close();
    m_telemetry.close();
    m_range.close();
    std::lock_guard lock(m_mutex);
    const std::int64_t n = m_written;
    const double span = m_lastTimeS - m_firstTimeS;
    // The mean rate of the recording; frames.csv holds each frame's own time.
    const double fps = n > 1 && span > 0 ? (n - 1) / span : 10.0;  // one frame: any rate replays it
    const nlohmann::json meta = {
        {"spec", {{"fps", fps}, {"frames", n}, {"width", m_size.width}, {"height", m_size.height}}},
        {"recorded", {{"source", m_setup.sourceUri}, {"started_utc", m_startedUtc}, {"frames", n}, {"duration_s", span}}},
        {"generator", "parallax recorder"}};
    std::ofstream out(fs::path(m_dir) / "clip.json");
    out << meta.dump(2) << "\n";
    if (!out && m_error.isOk()) m_error = Status::error(m_dir + "/clip.json: cannot write");
    return m_error;
}

}  // namespace parallax::pipeline
