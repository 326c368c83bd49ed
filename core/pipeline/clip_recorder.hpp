#pragma once
/// ClipRecorder: writes the raw stereo stream of any source (as captured, before rectification) into a
/// clip folder that opens again as `sample:DIR`, so flights recorded on the drone and sessions at the
/// desk are reviewed the same way. Lossless:
///   left/NNNNNN.png right/NNNNNN.png   the views exactly as decoded (8 or 16 bit, grey or BGR)
///   frames.csv                         frame,time_s,source_frame (times from the first recorded frame)
///   calibration.yaml                   the source's calibration (replay rectifies as live did)
///   config.yaml                        the configuration in force when recording started
///   telemetry.csv, range.csv           the speed and range inputs the pipeline was given, when any
///   clip.json                          frame rate, size, source, start time, counts
/// PNG encoding runs on the recorder's own thread; the caller only hands over the frame.
#include <atomic>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "base/bounded_queue.hpp"
#include "base/status.hpp"
#include "calib/calibration.hpp"
#include "config/pipeline_config.hpp"
#include "pipeline/pipeline.hpp"

namespace parallax::pipeline {

struct RecordingSetup {
    std::string sourceUri;
    config::PipelineConfig config;
    calib::StereoCalibration calibration;
};

class ClipRecorder {
public:
    /// Creates `dir` (which must not hold a clip already) and writes the calibration and config.
    static Result<std::unique_ptr<ClipRecorder>> start(const std::string& dir, const RecordingSetup& setup);
    ~ClipRecorder();  ///< finishes (drains the queue) if finish() was not called
    ClipRecorder(const ClipRecorder&) = delete;
    ClipRecorder& operator=(const ClipRecorder&) = delete;

    /// Queues one frame and the sensor inputs the pipeline got with it; waits when the writer is a
    /// second behind (a recording never loses a frame). Thread-safe.
    void add(const StereoFrame& frame, const SensorInputs& inputs);
    /// Writes what is queued, then clip.json; returns the first write error, if any. Idempotent.
    Status finish();

    const std::string& dir() const { return m_dir; }
    std::int64_t framesQueued() const { return m_queued; }
    std::int64_t framesWritten() const { return m_written; }

private:
    struct Item {
        StereoFrame frame;
        SensorInputs inputs;
    };
    ClipRecorder(std::string dir, RecordingSetup setup);
    void writeLoop();
    Status writeItem(const Item& item);

    std::string m_dir;
    RecordingSetup m_setup;
    BoundedQueue<Item> m_queue;
    std::thread m_writer;
    std::mutex m_mutex;  ///< guards m_error, m_finished, the first/last times
    Status m_error;
    bool m_finished = false;
    double m_firstTimeS = 0, m_lastTimeS = 0;
    double m_offsetS = 0;  ///< added to source times after the source jumped back
    cv::Size m_size;
    std::atomic<std::int64_t> m_queued{0}, m_written{0};
    std::ofstream m_frames, m_telemetry, m_range;
    std::string m_startedUtc;
};

}  // namespace parallax::pipeline
