#include "pipeline/engine.hpp"

#include "pipeline/clip_recorder.hpp"

#include <chrono>
#include <mutex>
#include <thread>

#include "base/bounded_queue.hpp"

namespace parallax::pipeline {
namespace {


struct Captured {
    StereoFrame frame;
    SensorInputs inputs;  ///< taken once, at capture: what the pipeline uses is what a recording keeps
};


}  // namespace

Engine::Engine(Pipeline& pipeline, capture::StereoSource& source, const capture::SensorTracks& tracks, Sink sink, Options options)
    : m_pipeline(pipeline), m_source(source), m_tracks(tracks), m_sink(std::move(sink)), m_options(options) {}

Status Engine::run() {
    const bool live = m_source.info().live;
    m_pipeline.setSingleFrameSource(m_source.info().frameCount == 1);
    std::mutex errorMutex;
    std::string error;  ///< the first error; read after the threads joined
    auto recordError = [&](const std::string& e) {
        std::lock_guard lock(errorMutex);
        if (error.empty()) error = e;
    };
    auto reachedLimit = [&](std::int64_t n) { return m_options.maxFrames >= 0 && n >= m_options.maxFrames; };

    if (!m_options.pipelined) {
        for (std::int64_t n = 0; !stopping() && !reachedLimit(n); ++n) {
            auto f = m_source.read();
            if (!f) return f.status();
            if (!f->has_value()) break;
            stampCaptureIfUnknown(**f);
            const SensorInputs inputs = inputsAt((*f)->timestampS);
            if (m_options.recorder) m_options.recorder->add(**f, inputs);
            auto r = m_pipeline.process(**f, inputs);
            if (!r) return r.status();
            r->latencyMs = msSince(r->captureNs);
            m_sink(std::move(*r));
            ++m_done;
        }
        return Status::ok();
    }

    // Frames reach the stages in order, so a failure at frame N leaves every frame before it to be finished, as the
    // serial loop does: a bad read ends capture only; a failed match skips the frames behind it; a failed finish
    // skips the frames behind it in both later stages.
    std::atomic<bool> matchFailed{false}, finishFailed{false};
    BoundedQueue<Captured> captured(2, live ? BoundedQueue<Captured>::WhenFull::DropOldest : BoundedQueue<Captured>::WhenFull::Wait);
    BoundedQueue<MatchedFrame> matched(1, BoundedQueue<MatchedFrame>::WhenFull::Wait);
    std::thread capture([&] {
        // A stage that failed needs nothing new: capture stops too.
        for (std::int64_t n = 0; !stopping() && !matchFailed && !finishFailed && !reachedLimit(n); ++n) {
            auto f = m_source.read();
            if (!f) {
                recordError(f.error());
                break;
            }
            if (!f->has_value()) break;
            stampCaptureIfUnknown(**f);
            SensorInputs inputs = inputsAt((*f)->timestampS);
            if (m_options.recorder) m_options.recorder->add(**f, inputs);
            if (!captured.push({std::move(**f), std::move(inputs)})) break;
        }
        captured.close();
    });
    std::thread finisher([&] {
        while (auto m = matched.pop()) {
            if (finishFailed) continue;  // behind a frame that failed here: drain without work
            auto r = m_pipeline.finish(std::move(*m));
            if (!r) {
                recordError(r.error());
                finishFailed = true;
                continue;
            }
            r->latencyMs = msSince(r->captureNs);
            m_sink(std::move(*r));
            ++m_done;
        }
    });
    // Matching on this thread: it overlaps with capture of frame N+1 and finishing of frame N-1.
    while (auto c = captured.pop()) {
        if (matchFailed || finishFailed) continue;
        auto m = m_pipeline.match(c->frame, c->inputs);
        if (!m) {
            recordError(m.error());
            matchFailed = true;
            continue;
        }
        matched.push(std::move(*m));
    }
    matched.close();
    capture.join();
    finisher.join();
    m_dropped = captured.dropped();
    if (!error.empty()) return Status::error(error);
    return Status::ok();
}

}  // namespace parallax::pipeline
