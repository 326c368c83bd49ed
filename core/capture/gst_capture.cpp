#include "capture/gst_capture.hpp"

#include <dlfcn.h>

#include <atomic>
#include <chrono>
#include <future>
#include <mutex>
#include <opencv2/videoio.hpp>
#include <thread>

#include "base/cancel.hpp"
#include "base/strings.hpp"

namespace parallax::capture {

struct GstCapture::State {
    cv::VideoCapture capture;
    bool abandoned = false;  ///< a call missed its deadline: its thread still owns `capture`
    std::mutex handshake;    ///< between a call's worker finishing and its caller giving up on it
    bool workerDone = false;
};

namespace {

/// Workers abandoned and still inside GStreamer, process-wide. Each holds a pipeline (and maybe a device); a
/// flight that reopens a dead stream every few seconds would pile them up, so opening stops at kMaxStuck.
std::atomic<int> g_stuckWorkers{0};
constexpr int kMaxStuck = 4;

/// Runs `call` on the capture on a thread of its own and waits for it up to the deadline or a cancellation.
template <class R, class Call>
Result<R> withDeadline(const std::shared_ptr<GstCapture::State>& state, Call call, double timeoutS, const std::string& what) {
    if (state->abandoned) return Status::error(what + ": the pipeline stopped answering earlier; reopen it");
    auto task = std::make_shared<std::packaged_task<R()>>([state, call] { return call(state->capture); });
    std::future<R> done = task->get_future();
    {
        std::lock_guard lock(state->handshake);
        state->workerDone = false;
    }
    std::thread worker([task, state] {
        (*task)();
        std::lock_guard lock(state->handshake);
        state->workerDone = true;
        if (state->abandoned) --g_stuckWorkers;  // it was given up on, and has come back
    });
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutS);
    while (done.wait_for(std::chrono::milliseconds(cancel::kPollMs)) != std::future_status::ready) {
        const bool cancelled = cancel::requested();
        if (cancelled || std::chrono::steady_clock::now() >= deadline) {
            std::unique_lock lock(state->handshake);
            if (state->workerDone) break;  // it came back just now: an ordinary result
            state->abandoned = true;
            ++g_stuckWorkers;
            lock.unlock();
            worker.detach();  // owns `task`, which owns a reference to `state`: the capture outlives this object
            return Status::error(what + (cancelled ? ": stopped by signal" : ": no answer within " + text::formatDouble(timeoutS) + " s"));
        }
    }
    worker.join();
    try {
        return done.get();
    } catch (const cv::Exception& e) {
        return Status::error(what + ": " + e.what());
    } catch (const std::exception& e) {
        return Status::error(what + ": " + e.what());
    }
}

/// GStreamer's C API, loaded at run time from the library OpenCV's backend uses (no -dev package needed; the
/// prototypes are GStreamer 1.x's stable ABI).
struct GstApi {
    using InitCheck = int (*)(int*, char***, void**);
    using ParseLaunchFull = void* (*)(const char*, void*, int, void**);
    using Unref = void (*)(void*);
    using ErrorFree = void (*)(void*);
    struct GError {
        std::uint32_t domain;
        int code;
        char* message;
    };
    InitCheck initCheck = nullptr;
    ParseLaunchFull parseLaunchFull = nullptr;
    Unref objectUnref = nullptr;
    ErrorFree errorFree = nullptr;
    bool ready = false;

    static const GstApi& get() {
        static const GstApi api = [] {
            GstApi a;
            void* gst = ::dlopen("libgstreamer-1.0.so.0", RTLD_NOW | RTLD_GLOBAL);
            void* glib = ::dlopen("libglib-2.0.so.0", RTLD_NOW | RTLD_GLOBAL);
            if (!gst || !glib) return a;
            a.initCheck = reinterpret_cast<InitCheck>(::dlsym(gst, "gst_init_check"));
            a.parseLaunchFull = reinterpret_cast<ParseLaunchFull>(::dlsym(gst, "gst_parse_launch_full"));
            a.objectUnref = reinterpret_cast<Unref>(::dlsym(gst, "gst_object_unref"));
            a.errorFree = reinterpret_cast<ErrorFree>(::dlsym(glib, "g_error_free"));
            a.ready = a.initCheck && a.parseLaunchFull && a.objectUnref && a.errorFree && a.initCheck(nullptr, nullptr, nullptr);
            return a;
        }();
        return api;
    }
};

}  // namespace

std::string GstCapture::parseProblem(const std::string& pipeline) {
    const GstApi& api = GstApi::get();
    if (!api.ready) return {};
    constexpr int kFatalErrors = 1;  // GST_PARSE_FLAG_FATAL_ERRORS: no partial pipeline on an unknown element
    void* error = nullptr;
    void* element = api.parseLaunchFull(pipeline.c_str(), nullptr, kFatalErrors, &error);
    std::string problem;
    if (error) {
        const auto* e = static_cast<GstApi::GError*>(error);
        problem = e->message ? e->message : "GStreamer could not parse it";
        api.errorFree(error);
    } else if (!element) {
        problem = "GStreamer could not parse it";
    }
    if (element) api.objectUnref(element);  // parsing creates the elements but starts nothing
    return problem;
}

Result<std::unique_ptr<GstCapture>> GstCapture::open(const std::string& pipeline, double timeoutS) {
    const std::string what = "gst: pipeline '" + pipeline + "'";
    if (const std::string problem = parseProblem(pipeline); !problem.empty()) return Status::error(what + ": " + problem);
    if (g_stuckWorkers >= kMaxStuck)
        return Status::error(what + ": not started: " + std::to_string(g_stuckWorkers.load()) +
                             " earlier GStreamer calls are still stuck (the stream or device does not answer)");
    std::unique_ptr<GstCapture> c(new GstCapture);
    c->m_state = std::make_shared<State>();
    c->m_pipeline = pipeline;
    auto opened = withDeadline<bool>(c->m_state, [pipeline](cv::VideoCapture& cap) { return cap.open(pipeline, cv::CAP_GSTREAMER); },
                                     timeoutS, what + " did not start");
    if (!opened) return opened.status();
    if (!*opened) return Status::error(what + " did not start (bad caps, or unreachable stream; try it with gst-launch-1.0)");
    c->m_fps = c->m_state->capture.get(cv::CAP_PROP_FPS);
    c->m_size = {static_cast<int>(c->m_state->capture.get(cv::CAP_PROP_FRAME_WIDTH)),
                 static_cast<int>(c->m_state->capture.get(cv::CAP_PROP_FRAME_HEIGHT))};
    return c;
}

GstCapture::~GstCapture() = default;  // an abandoned capture lives on in its detached thread

Result<cv::Mat> GstCapture::read(double timeoutS) {
    return withDeadline<cv::Mat>(
        m_state,
        [](cv::VideoCapture& cap) {
            cv::Mat m;
            if (!cap.read(m)) m.release();
            return m;
        },
        timeoutS, "gst: pipeline '" + m_pipeline + "': read");
}

}  // namespace parallax::capture
