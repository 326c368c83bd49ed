#include "views2d/compare_view.hpp"

#include <QFileDialog>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QScrollArea>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <cmath>
#include <memory>

#include <opencv2/core.hpp>

#include "config/config_io.hpp"
#include "config/registry.hpp"
#include "engine/engine_bridge.hpp"
#include "flight/flight_messages.hpp"
#include "stereo/disparity_colormap.hpp"
#include "views2d/flight_link_view.hpp"
#include "views2d/image_view.hpp"
#include "views2d/mat_qimage.hpp"

namespace parallax::ui {
namespace {

constexpr double kAgreePx = 1.0;  ///< disparities within this are "the same" in the summary
constexpr double kFullRedPx = 4.0;

QString fmt(double v, int decimals = 3) { return std::isfinite(v) ? QString::number(v, 'f', decimals) : QString("-"); }

struct Agreement {
    double bothValid = 0, agree = 0, onlyA = 0, onlyB = 0;  ///< shares of all pixels (agree: of bothValid)
};

Agreement agreementOf(const stereo::DisparityMap& a, const stereo::DisparityMap& b) {
    Agreement out;
    if (a.disparity16.size() != b.disparity16.size() || a.disparity16.empty()) return out;
    std::int64_t both = 0, same = 0, onlyA = 0, onlyB = 0;
    for (int y = 0; y < a.valid.rows; ++y) {
        const auto* va = a.valid.ptr<std::uint8_t>(y);
        const auto* vb = b.valid.ptr<std::uint8_t>(y);
        const auto* da = a.disparity16.ptr<std::int16_t>(y);
        const auto* db = b.disparity16.ptr<std::int16_t>(y);
        for (int x = 0; x < a.valid.cols; ++x) {
            if (va[x] && vb[x]) {
                ++both;
                same += std::abs(da[x] - db[x]) <= kAgreePx * 16;
            } else {
                onlyA += va[x] && !vb[x];
                onlyB += vb[x] && !va[x];
            }
        }
    }
    const double total = static_cast<double>(a.valid.total());
    out.bothValid = both / total;
    out.agree = both > 0 ? static_cast<double>(same) / both : NAN;
    out.onlyA = onlyA / total;
    out.onlyB = onlyB / total;
    return out;
}

std::optional<mavlink::ObstacleDistance> sectorsOf(const pipeline::FrameResult& r, const config::PipelineConfig& cfg) {
    if (!r.regions) return std::nullopt;
    return flight::obstacleDistanceMessage(r.regions->sectorsCm, r.regions->maxDistanceCm, cfg, 0);
}

/// One configuration's line of the frame summary: what the flight controller and the drone would get from it.
QStringList frameFacts(const pipeline::FrameResult& r) {
    const double density = r.disparity.valid.empty() ? NAN : static_cast<double>(cv::countNonZero(r.disparity.valid)) / r.disparity.valid.total();
    double nearestObstacle = INFINITY;
    for (const auto& o : r.obstacles) nearestObstacle = std::min(nearestObstacle, o.centerM[2] - o.radiusM);
    int blocked = 0, covered = 0;
    double nearestSector = INFINITY;
    QString waypoint = "-";
    if (r.regions) {
        for (std::uint16_t cm : r.regions->sectorsCm) {
            if (cm == ground::kSectorUnknown) continue;
            ++covered;
            if (cm <= r.regions->maxDistanceCm) {
                ++blocked;
                nearestSector = std::min(nearestSector, cm / 100.0);
            }
        }
        waypoint = r.regions->waypoint.rotate ? QString("rotate") : QString::fromStdString(r.regions->waypoint.side);
    }
    double matchMs = NAN;
    for (const auto& st : r.stageTimes)
        if (st.stage == pipeline::Stage::Match) matchMs = st.ms;
    return {QString::fromStdString(r.matcherName),
            fmt(density),
            QString("%1%2").arg(r.obstacles.size()).arg(std::isfinite(nearestObstacle) ? QString(", nearest %1 m").arg(fmt(nearestObstacle, 2)) : QString()),
            r.regions ? QString("%1 of %2%3").arg(blocked).arg(covered).arg(std::isfinite(nearestSector) ? QString(", nearest %1 m").arg(fmt(nearestSector, 2)) : QString())
                      : QString("ground path off"),
            waypoint,
            fmt(matchMs, 1)};
}

/// On the worker: A's job, then B's when A's succeeded (shared, for the GUI thread to read). A throw becomes A's error:
/// it must not escape the QtConcurrent task (Qt would keep it and rethrow it from waitForFinished, in the destructor).
template <class T, class RunA, class RunB>
std::pair<std::shared_ptr<Result<T>>, std::shared_ptr<Result<T>>> runBoth(RunA runA, RunB runB) {
    auto a = std::make_shared<Result<T>>(Status::error("not run"));
    auto b = std::make_shared<Result<T>>(Status::error("not run"));
    try {
        *a = runA();
        if (*a) *b = runB();
    } catch (const std::exception& e) {
        *a = Status::error(std::string("failed: ") + e.what());
    } catch (...) {
        *a = Status::error("failed: an unknown error");
    }
    return {a, b};
}

/// Why a finished job's results cannot be shown (empty when they can): another clip was opened meanwhile (they are not
/// of the frame or clip on screen), or A's or B's error.
template <class T>
QString jobFailure(const EngineBridge& engine, const std::string& uri, const Result<T>& a, const Result<T>& b, const QString& job) {
    if (engine.sourceUri() != uri) return "Another clip was opened during the " + job + ": run it again.";
    if (!a) return QString::fromStdString("A: " + a.error());
    if (!b) return QString::fromStdString("B: " + b.error());
    return {};
}

}  // namespace

QImage disparityDifferenceImage(const stereo::DisparityMap& a, const stereo::DisparityMap& b) {
    if (a.disparity16.size() != b.disparity16.size() || a.disparity16.empty()) return {};
    QImage img(a.disparity16.cols, a.disparity16.rows, QImage::Format_RGB32);
    for (int y = 0; y < img.height(); ++y) {
        const auto* va = a.valid.ptr<std::uint8_t>(y);
        const auto* vb = b.valid.ptr<std::uint8_t>(y);
        const auto* da = a.disparity16.ptr<std::int16_t>(y);
        const auto* db = b.disparity16.ptr<std::int16_t>(y);
        auto* out = reinterpret_cast<QRgb*>(img.scanLine(y));
        for (int x = 0; x < img.width(); ++x) {
            if (va[x] && vb[x]) {
                const double diff = std::abs(da[x] - db[x]) / 16.0;
                const int v = static_cast<int>(std::lround(255.0 * std::min(1.0, diff / kFullRedPx)));
                out[x] = qRgb(v, v / 4, v / 4);
            } else if (va[x] || vb[x]) {
                out[x] = qRgb(40, 90, 230);
            } else {
                out[x] = qRgb(45, 45, 45);
            }
        }
    }
    return img;
}

CompareView::CompareView(EngineBridge& engine, std::function<qint64()> currentFrame, QWidget* parent)
    : QWidget(parent), m_engine(engine), m_currentFrame(std::move(currentFrame)) {
    auto* layout = new QVBoxLayout(this);
    auto* bRow = new QHBoxLayout;
    m_bLabel = new QLabel("B: none chosen", this);
    m_fromFile = new QPushButton("B from file...", this);
    QPushButton* load = m_fromFile;
    m_fromTune = new QPushButton("B = tune's best", this);
    m_fromUndo = new QPushButton("B = before the last change", this);
    m_compare = new QPushButton("Compare this frame", this);
    m_score = new QPushButton("Score both on the clip", this);
    m_compare->setToolTip("Process the frame on screen under A (the config in force) and B, each by a fresh pipeline");
    m_score->setToolTip("Run the whole clip under A and under B and show their scores (docs/tuning.md)");
    for (QWidget* w : std::initializer_list<QWidget*>{m_bLabel, load, m_fromTune, m_fromUndo, m_compare, m_score}) bRow->addWidget(w);
    bRow->addStretch();
    layout->addLayout(bRow);
    m_message = new QLabel(this);
    m_message->setWordWrap(true);
    m_message->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_message);
    connect(load, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, "Config B", {}, "YAML config (*.yaml *.yml)");
        if (!path.isEmpty()) loadConfigB(path);
    });
    connect(m_fromTune, &QPushButton::clicked, this, [this] {
        if (auto c = m_tuneBest ? m_tuneBest() : std::nullopt) setConfigB(*c, "the Tune dock's best");
        else say("The Tune dock has no finished search to take a best from.", true);
    });
    connect(m_fromUndo, &QPushButton::clicked, this, [this] {
        if (auto c = m_beforeLastChange ? m_beforeLastChange() : std::nullopt) setConfigB(*c, "the config before the last change");
        else say("No change to undo yet.", true);
    });
    connect(m_compare, &QPushButton::clicked, this, [this] { compareFrame(m_currentFrame ? m_currentFrame() : -1); });
    connect(m_score, &QPushButton::clicked, this, [this] { scoreBoth(); });

    auto* grid = new QGridLayout;
    m_dispA = new ImageView("A: disparity (config in force)", this);
    m_dispB = new ImageView("B: disparity", this);
    m_diff = new ImageView("|A - B|: black same, red up to 4 px, blue only one has it", this);
    m_sectorsA = new SectorPlot(this);
    m_sectorsB = new SectorPlot(this);
    grid->addWidget(m_dispA, 0, 0);
    grid->addWidget(m_dispB, 0, 1);
    grid->addWidget(m_diff, 0, 2);
    grid->addWidget(new QLabel("A: sectors sent", this), 1, 0);
    grid->addWidget(new QLabel("B: sectors sent", this), 1, 1);
    grid->addWidget(m_sectorsA, 2, 0);
    grid->addWidget(m_sectorsB, 2, 1);
    m_summary = new QLabel("Choose B, then Compare this frame.", this);
    m_summary->setWordWrap(true);
    m_summary->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_summary->setAlignment(Qt::AlignTop | Qt::AlignLeft);
    grid->addWidget(m_summary, 1, 2, 2, 1);
    layout->addLayout(grid, 1);
    m_scoreTable = new QLabel(this);
    m_scoreTable->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_scoreTable);
    setBusy(false);
    say({}, false);
}

CompareView::~CompareView() {
    m_cancel = true;
    m_work.waitForFinished();
}

void CompareView::setSources(ConfigSource tuneBest, ConfigSource beforeLastChange) {
    m_tuneBest = std::move(tuneBest);
    m_beforeLastChange = std::move(beforeLastChange);
}

void CompareView::setConfigB(const config::PipelineConfig& b, const QString& name) {
    m_b = b;
    m_bName = name;
    m_bLabel->setText("B: " + name);
    setBusy(m_busy);
}

bool CompareView::loadConfigB(const QString& path) {
    auto loaded = config::loadConfigFile(path.toStdString());
    if (!loaded.config) {
        say("Config B not loaded (B is unchanged):\n" + QString::fromStdString(loaded.report()), true);
        return false;
    }
    setConfigB(*loaded.config, path);
    say({}, false);
    return true;
}

void CompareView::say(const QString& text, bool isError) {
    m_message->setStyleSheet(isError ? "color: #c22" : "");
    m_message->setText(text);
    m_message->setVisible(!text.isEmpty());
}

QString CompareView::message() const { return m_message->text(); }

void CompareView::setBusy(bool busy) {
    m_busy = busy;
    m_compare->setEnabled(!busy && m_b.has_value());
    m_score->setEnabled(!busy && m_b.has_value());
    m_fromFile->setEnabled(!busy);
    m_fromTune->setEnabled(!busy);
    m_fromUndo->setEnabled(!busy);
}

bool CompareView::clipOfEngine(pipeline::ClipEntry& clip, QString& why) const {
    const pipeline::Runner* runner = m_engine.runner();
    if (!runner) {
        why = "Open a clip first.";
        return false;
    }
    if (!runner->sourceInfo().seekable || runner->sourceInfo().frameCount <= 0) {
        why = "A live source cannot be compared frame by frame: record it and open the recording.";
        return false;
    }
    clip = {m_engine.sourceUri(), 1.0};  // its calibration and self mask are options of the URI
    return true;
}

bool CompareView::compareFrame(qint64 index) {
    pipeline::ClipEntry clip;
    QString why;
    if (m_busy) why = "A comparison or scoring is running.";
    else if (!m_b) why = "Choose a config B first.";
    else if (index < 0) why = "No frame on screen yet.";
    if (why.isEmpty()) clipOfEngine(clip, why);
    if (!why.isEmpty()) {
        say(why, true);
        Q_EMIT compared(false, why);
        return false;
    }
    m_aUsed = m_engine.config();
    m_bUsed = *m_b;
    m_bNameUsed = m_bName;
    setBusy(true);
    say(QString("Processing frame %1 under A and B...").arg(index), false);
    m_work = QtConcurrent::run([this, clip, index, a = m_aUsed, b = m_bUsed] {
        const auto [ra, rb] = runBoth<pipeline::FrameResult>([&] { return pipeline::processClipFrame(clip, index, a); },
                                                             [&] { return pipeline::processClipFrame(clip, index, b); });
        QMetaObject::invokeMethod(this, [this, ra, rb, uri = clip.source] {
            setBusy(false);
            if (const QString failure = jobFailure(m_engine, uri, *ra, *rb, "comparison"); !failure.isEmpty()) {
                say(failure, true);
                Q_EMIT compared(false, failure);
                return;
            }
            m_resultA = **ra;
            m_resultB = **rb;
            say({}, false);
            showComparison();
            Q_EMIT compared(true, summary());
        }, Qt::QueuedConnection);
    });
    return true;
}

const QImage& CompareView::differenceImage() const { return m_diff->image(); }
QString CompareView::summary() const { return m_summary->text(); }

void CompareView::showComparison() {
    const pipeline::FrameResult& a = *m_resultA;
    const pipeline::FrameResult& b = *m_resultB;
    m_dispA->setImage(toQImage(stereo::colorizeDisparity(a.disparity)));
    m_dispB->setImage(toQImage(stereo::colorizeDisparity(b.disparity)));
    m_diff->setImage(disparityDifferenceImage(a.disparity, b.disparity));
    m_sectorsA->set(sectorsOf(a, m_aUsed), {});
    m_sectorsB->set(sectorsOf(b, m_bUsed), {});
    const config::Registry& registry = config::Registry::instance();
    QString text = QString("<b>Frame %1</b>. B: %2.<br>").arg(a.index).arg(m_bNameUsed.toHtmlEscaped());
    const auto keys = registry.differences(m_aUsed, m_bUsed);
    if (keys.empty()) text += "A and B are the same config.<br>";
    for (const auto& key : keys) {
        const config::Entry* e = registry.find(key);
        text += QString("<tt>%1</tt>: %2 &rarr; %3<br>")
                    .arg(QString::fromStdString(key), QString::fromStdString(param::toText(e->get(m_aUsed))).toHtmlEscaped(),
                         QString::fromStdString(param::toText(e->get(m_bUsed))).toHtmlEscaped());
    }
    const Agreement agree = agreementOf(a.disparity, b.disparity);
    text += QString("Both have a disparity at %1 of the pixels, within 1 px of each other at %2 of those; only A at %3, only B at %4.<br>")
                .arg(fmt(agree.bothValid), fmt(agree.agree), fmt(agree.onlyA), fmt(agree.onlyB));
    const QStringList rows = {"matcher", "valid disparity", "obstacles", "blocked sectors", "waypoint", "match ms"};
    const QStringList fa = frameFacts(a), fb = frameFacts(b);
    text += "<table cellspacing=4><tr><th></th><th>A</th><th>B</th></tr>";
    for (int i = 0; i < rows.size(); ++i) text += QString("<tr><td>%1</td><td>%2</td><td>%3</td></tr>").arg(rows[i], fa[i], fb[i]);
    text += "</table>";
    m_summary->setText(text);
}

bool CompareView::scoreBoth() {
    pipeline::ClipEntry clip;
    QString why;
    if (m_busy) why = "A comparison or scoring is running.";
    else if (!m_b) why = "Choose a config B first.";
    if (why.isEmpty()) clipOfEngine(clip, why);
    if (!why.isEmpty()) {
        say(why, true);
        Q_EMIT scored(false, why);
        return false;
    }
    setBusy(true);
    say("Scoring the clip under A and B (B judged against the truth's sectors under A, as tune does)...", false);
    m_work = QtConcurrent::run([this, clip, a = m_engine.config(), b = *m_b] {
        const auto cancelled = [this] { return m_cancel.load(); };
        const auto [sa, sb] = runBoth<pipeline::ClipScore>([&] { return pipeline::scoreClip(clip, a, {}, nullptr, true, cancelled); },
                                                           [&] { return pipeline::scoreClip(clip, b, {}, &a, true, cancelled); });  // one truth: A's
        QMetaObject::invokeMethod(this, [this, sa, sb, uri = clip.source] {
            setBusy(false);
            if (const QString failure = jobFailure(m_engine, uri, *sa, *sb, "scoring"); !failure.isEmpty()) {
                say(failure, true);
                Q_EMIT scored(false, failure);
                return;
            }
            m_scores = {**sa, **sb};
            say({}, false);
            showScores();
            Q_EMIT scored(true, m_scoreTable->text());
        }, Qt::QueuedConnection);
    });
    return true;
}

void CompareView::showScores() {
    auto row = [](const char* name, double a, double b, int decimals = 3) {
        return QString("<tr><td>%1</td><td>%2</td><td>%3</td></tr>").arg(name, fmt(a, decimals), fmt(b, decimals));
    };
    const auto& a = m_scores[0];
    const auto& b = m_scores[1];
    QString t = QString("<b>Scores on the clip</b> (%1 frames)<table cellspacing=4><tr><th></th><th>A</th><th>B</th></tr>").arg(a.frames);
    if (a.hasTruth) {
        t += row("recall", a.recall, b.recall) + row("precision", a.precision, b.precision) +
             row("sectors missed", a.sectorMissedShare, b.sectorMissedShare) + row("sector error p95 m", a.sectorErrorP95M, b.sectorErrorP95M, 2);
    }
    t += row("density", a.density, b.density) + row("left-right consistency", a.leftRightConsistency, b.leftRightConsistency) +
         row("sector flips", a.sectorFlipShare, b.sectorFlipShare) + row("road residual px", a.roadResidualPx, b.roadResidualPx, 2) +
         row("frames/s", a.framesPerSecond, b.framesPerSecond, 1) + "</table>";
    m_scoreTable->setText(t);
}

}  // namespace parallax::ui
