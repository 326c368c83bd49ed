#pragma once
/// Pipeline: the stages in order, in two halves so that two frames can be in flight:
///   match():  rectify -> grey -> (mode) -> match                     (the matcher's threads)
///   finish(): guided filter -> opening -> culling -> reproject -> threshold -> spheres -> ids
/// process() runs both back to back; tests and simple tools call it directly. configure() builds a new
/// immutable snapshot (config, rectifier, matchers) and swaps it in; a frame keeps the snapshot it was
/// matched with through finish(), so no frame sees half a change. match() and finish() may run on two
/// threads at once (one caller each); configure() may be called from any thread (calls are serialised, each gives
/// a new generation). configure() rebuilds only what the changed sections need: the rectifier's maps when the
/// calibration or rectify.* changed, the matchers when a section they are built from changed, the band threads
/// when stereo.threads changed; every other key only takes a new snapshot.
#include <atomic>
#include <limits>
#include <map>
#include <memory>
#include <mutex>

#include "base/frame.hpp"
#include "base/frame_sequence.hpp"
#include "calib/calibration.hpp"
#include "calib/rectifier.hpp"
#include "capture/sensor_tracks.hpp"
#include "config/pipeline_config.hpp"
#include "pipeline/frame_result.hpp"
#include "stereo/matcher.hpp"

namespace parallax::pipeline {

/// What the drone's other sensors say at the frame's time.
struct SensorInputs {
    bool hasSpeed = false;  ///< a speed sample exists (false: threshold.manual_speed_mps is used)
    double speedMps = std::numeric_limits<double>::quiet_NaN();  ///< as measured: implausible values are rejected (counted)
    std::vector<filter::RangeReading> ranges;                    ///< empty: no track (cull.manual_distance_m is used)
};

/// Sensor inputs at time t from a clip's tracks (readings carry their age).
SensorInputs sensorInputsAt(const capture::SensorTracks& tracks, double t);
/// Live inputs (fly's MAVLink) where they exist, else a recording's tracks at time t, input by input: a recorded clip
/// flown on the bench with no flight controller attached is processed exactly as `run` and the desk app process it.
SensorInputs liveOrRecorded(SensorInputs live, const capture::SensorTracks& tracks, double t);

/// Everything one configuration needs, built once by configure() and then only read.
struct Snapshot {
    config::PipelineConfig config;
    calib::StereoCalibration calibration;
    calib::Rectifier rectifier;
    /// Shared with the next snapshot while no key they are built from changes (a filter slider rebuilds nothing).
    std::shared_ptr<stereo::Matcher> matcher;      ///< fixed mode, or the slow one
    std::shared_ptr<stereo::Matcher> fastMatcher;  ///< mode.enabled only
    int numDisparities = 0;                        ///< searched: stereo.num_disparities, raised by stereo.min_range_m
    std::uint64_t generation = 0;
};

/// A frame between the two halves.
struct MatchedFrame {
    FrameResult result;
    std::shared_ptr<const Snapshot> snapshot;
    std::vector<filter::RangeReading> ranges;
    int spreadPx = 0;  ///< the matcher's window radius (how far it spreads disparities over outlines)
    std::uint64_t seekEpoch = 0;  ///< the engine's: frames matched before a seek are not finished
    /// The engine's: read before a seek's target only to bring back the history its result depends on (finished,
    /// never delivered).
    bool warmUp = false;
};

class Pipeline {
public:
    /// Applies config and calibration. On failure the previous configuration stays in force.
    Status configure(const config::PipelineConfig& config, const calib::StereoCalibration& calibration);
    /// What the last successful configure() rebuilt (for tests and the latency benchmark).
    struct Rebuilt {
        bool rectifier = false, matchers = false, threads = false;
    };
    Rebuilt lastRebuilt() const;
    Result<FrameResult> process(const StereoFrame& frame, const SensorInputs& inputs = {});
    /// givenDisparityPx, when set (CV_32F px of the rectified left view; <= 0 or not finite = invalid), is used instead of
    /// the matcher's: the rest of the path is the same. `score` gets the sectors of the ground truth this way.
    Result<MatchedFrame> match(const StereoFrame& frame, const SensorInputs& inputs, const cv::Mat* givenDisparityPx = nullptr);
    Result<FrameResult> finish(MatchedFrame&& matched);

    /// The configuration now in force (a copy; thread-safe).
    config::PipelineConfig config() const;
    std::shared_ptr<const Snapshot> snapshot() const;
    std::uint64_t generation() const;
    /// A source of one frame (an image pair) has no second frame to confirm an obstacle in: the k-of-n
    /// confirmation of the sectors is skipped for it (the engine and the desk app's runner set this).
    void setSingleFrameSource(bool single) { m_singleFrameSource.store(single); }
    /// How many frames before a frame its result depends on: the k-of-n confirmation's window less one, 0 when
    /// every frame stands alone (sectors.confirm_frames 1, no ground path, a one-frame source). An interactive seek
    /// reads them first, so a frame shows what a run through the clip gives it. Thread-safe.
    int historyFrames() const;
    /// Sensor inputs rejected so far, per reason (thread-safe).
    std::map<RejectedInput, std::uint64_t> rejectionCounts() const;

private:
    std::mutex m_configureMutex;  ///< one configure() at a time: each builds on the one before
    mutable std::mutex m_mutex;   ///< guards m_snapshot and m_rebuilt
    std::shared_ptr<const Snapshot> m_snapshot;
    Rebuilt m_rebuilt;
    stereo::SharedPool m_pool;  ///< the band threads of this pipeline's matchers (configure() only)
    int m_poolThreads = -1;
    // match() side
    filter::ModeSelector m_mode;
    mutable std::mutex m_rejectMutex;
    std::map<RejectedInput, std::uint64_t> m_rejections;
    /// Counts the reason and lists the input with why in the frame's result ("speed nan: rejected, ...").
    void reject(FrameResult& r, const RejectedInput& reason, const std::string& input, const std::string& why);
    // finish() side
    obstacle::ObstacleTracker m_tracker;
    FrameSequence m_trackSequence;  ///< restarts the tracker on a seek or loop
    ground::FuzzyRoadTable m_fuzzy;
    ground::GridConfirmation m_gridConfirmation;  ///< k-of-n over frames: one frame's speck never reaches the sectors
    double m_lastTimestamp = std::numeric_limits<double>::quiet_NaN();
    std::atomic<bool> m_singleFrameSource = false;  ///< set by the engine's thread, read by any (historyFrames)
    cv::Mat m_scratch, m_openingCount;
};

}  // namespace parallax::pipeline
