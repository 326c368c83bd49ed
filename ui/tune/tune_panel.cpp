#include "tune/tune_panel.hpp"

#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPainter>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QStandardPaths>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <cmath>

#include "config/registry.hpp"
#include "engine/engine_bridge.hpp"
#include "pipeline/clip_score.hpp"

namespace parallax::ui {
namespace {

QString number(double v) { return std::isfinite(v) ? QString::number(v, 'g', 4) : QString("-"); }

/// Keys a search can vary: every bool and enum, and numbers with a registry range.
bool tunable(const param::Info& info) {
    return info.type == param::Type::Bool || info.type == param::Type::Enum ||
           ((info.type == param::Type::Int || info.type == param::Type::Double) && info.hasRange());
}

}  // namespace

TunePlot::TunePlot(QWidget* parent) : QWidget(parent) { setMinimumHeight(120); }

void TunePlot::setObjectives(std::vector<double> objectives) {
    m_objectives = std::move(objectives);
    update();
}

void TunePlot::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), palette().base());
    const QRect area = rect().adjusted(52, 10, -10, -22);
    p.setPen(palette().mid().color());
    p.drawRect(area);
    double lo = INFINITY, hi = -INFINITY;
    for (double v : m_objectives)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    p.setPen(palette().text().color());
    if (!std::isfinite(lo)) {
        p.drawText(area, Qt::AlignCenter, m_objectives.empty() ? "no trials yet" : "no trial scored yet");
        return;
    }
    // Objectives span decades (a sector miss weighs 100): a log axis then, so the good trials are told apart.
    const bool logAxis = lo > 0 && hi > 100 * lo;
    auto y = [&](double v) { return logAxis ? std::log10(v) : v; };
    double yLo = y(lo), yHi = y(hi);
    if (yHi == yLo) yHi = yLo + 1;
    const int n = static_cast<int>(m_objectives.size());
    auto px = [&](int i) { return area.left() + (n > 1 ? i * area.width() / (n - 1) : area.width() / 2); };
    auto py = [&](double v) { return area.bottom() - static_cast<int>((y(v) - yLo) / (yHi - yLo) * area.height()); };
    p.drawText(QRect(0, area.top() - 6, 50, 14), Qt::AlignRight, number(hi));
    p.drawText(QRect(0, area.bottom() - 8, 50, 14), Qt::AlignRight, number(lo));
    p.drawText(QRect(area.left(), area.bottom() + 4, area.width(), 16), Qt::AlignCenter,
               QString("trial (%1 of them)%2; lower is better").arg(n).arg(logAxis ? ", log scale" : ""));
    double best = INFINITY;
    QPoint last(-1, -1);
    for (int i = 0; i < n; ++i) {
        const double v = m_objectives[static_cast<std::size_t>(i)];
        if (std::isfinite(v)) {
            p.setPen(Qt::NoPen);
            p.setBrush(QColor(30, 90, 200));
            p.drawEllipse(QPoint(px(i), py(v)), 3, 3);
            best = std::min(best, v);
        }
        if (!std::isfinite(best)) continue;
        const QPoint here(px(i), py(best));
        if (last.x() >= 0) {  // a staircase: the best so far holds until a trial beats it
            p.setPen(QPen(QColor(200, 30, 30), 2));
            p.drawLine(last, QPoint(here.x(), last.y()));
            p.drawLine(QPoint(here.x(), last.y()), here);
        }
        last = here;
    }
}

TunePanel::TunePanel(EngineBridge& engine, ApplyChange applyChange, QWidget* parent)
    : QWidget(parent), m_engine(engine), m_applyChange(std::move(applyChange)) {
    auto* layout = new QVBoxLayout(this);
    m_filter = new QLineEdit(this);
    m_filter->setPlaceholderText("Filter keys (e.g. census, guided)");
    m_filter->setClearButtonEnabled(true);
    layout->addWidget(m_filter);
    m_keys = new QListWidget(this);
    m_keys->setToolTip("Tick the keys to search; each over its registry range (enums and bools: every value)");
    m_keys->setMinimumHeight(150);  // about eight keys
    layout->addWidget(m_keys, 2);
    fillKeyList();
    connect(m_filter, &QLineEdit::textChanged, this, [this](const QString& text) {
        for (int i = 0; i < m_keys->count(); ++i) m_keys->item(i)->setHidden(!m_keys->item(i)->text().contains(text, Qt::CaseInsensitive));
    });

    auto* form = new QFormLayout;
    m_objective = new QComboBox(this);
    m_objective->addItem("obstacles (needs ground truth)", static_cast<int>(tune::Objective::Obstacles));
    m_objective->addItem("sectors (needs ground truth)", static_cast<int>(tune::Objective::Sectors));
    m_objective->addItem("unsupervised (any clip)", static_cast<int>(tune::Objective::Unsupervised));
    m_objective->setToolTip("What is minimised; docs/tuning.md explains each");
    form->addRow("Objective", m_objective);
    m_budget = new QSpinBox(this);
    m_budget->setRange(1, 10000);
    m_budget->setValue(12);
    m_budget->setToolTip("Trials after the config in force (each runs the whole clip)");
    form->addRow("Budget (trials)", m_budget);
    auto* manifestRow = new QHBoxLayout;
    m_manifest = new QLineEdit(this);
    m_manifest->setPlaceholderText("the open clip");
    m_manifest->setToolTip("A clips manifest (YAML, as for parallax-cli score); empty: the clip that is open");
    auto* browse = new QPushButton("Browse...", this);
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, "Clips manifest", {}, "Clips manifest (*.yaml *.yml)");
        if (!path.isEmpty()) m_manifest->setText(path);
    });
    manifestRow->addWidget(m_manifest);
    manifestRow->addWidget(browse);
    form->addRow("Clips", manifestRow);
    layout->addLayout(form);

    auto* buttons = new QHBoxLayout;
    m_startButton = new QPushButton("Start", this);
    m_stopButton = new QPushButton("Stop", this);
    m_applyButton = new QPushButton("Apply best", this);
    m_stopButton->setEnabled(false);
    m_applyButton->setEnabled(false);
    m_applyButton->setToolTip("Set the tuned keys to the best trial's values (one undo step)");
    buttons->addWidget(m_startButton);
    buttons->addWidget(m_stopButton);
    buttons->addWidget(m_applyButton);
    layout->addLayout(buttons);
    connect(m_startButton, &QPushButton::clicked, this, [this] { start(); });
    connect(m_stopButton, &QPushButton::clicked, this, [this] { stop(); });
    connect(m_applyButton, &QPushButton::clicked, this, [this] { applyBest(); });

    m_progress = new QProgressBar(this);
    m_progress->setFormat("%v / %m trials");
    m_progress->setValue(0);
    layout->addWidget(m_progress);
    m_plot = new TunePlot(this);
    layout->addWidget(m_plot, 1);
    m_status = new QLabel(this);
    m_status->setWordWrap(true);
    m_status->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_status);
}

TunePanel::~TunePanel() {
    m_stop = true;
    m_run.waitForFinished();
}

void TunePanel::fillKeyList() {
    // A few keys that matter on most cameras are ticked to start with.
    const QStringList startWith = {"census.window", "guided.epsilon"};
    for (const auto& e : config::Registry::instance().entries()) {
        if (!tunable(e.info)) continue;
        const QString key = QString::fromStdString(e.info.key);
        auto* item = new QListWidgetItem(QString::fromStdString(e.info.label) + "  (" + key + ")", m_keys);
        item->setData(Qt::UserRole, key);
        item->setToolTip(QString::fromStdString(e.info.help));
        item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
        item->setCheckState(startWith.contains(key) ? Qt::Checked : Qt::Unchecked);
    }
}

void TunePanel::setKeys(const QStringList& keys) {
    for (int i = 0; i < m_keys->count(); ++i)
        m_keys->item(i)->setCheckState(keys.contains(m_keys->item(i)->data(Qt::UserRole).toString()) ? Qt::Checked : Qt::Unchecked);
}

QStringList TunePanel::keys() const {
    QStringList out;
    for (int i = 0; i < m_keys->count(); ++i)
        if (m_keys->item(i)->checkState() == Qt::Checked) out << m_keys->item(i)->data(Qt::UserRole).toString();
    return out;
}

void TunePanel::setObjective(tune::Objective objective) { m_objective->setCurrentIndex(m_objective->findData(static_cast<int>(objective))); }
void TunePanel::setBudget(int trials) { m_budget->setValue(trials); }
void TunePanel::setManifest(const QString& path) { m_manifest->setText(path); }
void TunePanel::setOutDir(const QString& dir) { m_outDir = dir; }

void TunePanel::setInputsEnabled(bool enabled) {
    for (QWidget* w : std::initializer_list<QWidget*>{m_filter, m_keys, m_objective, m_budget, m_manifest, m_startButton}) w->setEnabled(enabled);
    m_stopButton->setEnabled(!enabled);
    if (!enabled) m_applyButton->setEnabled(false);
}

void TunePanel::setMessage(const QString& text, bool isError) {
    m_status->setStyleSheet(isError ? "color: #c22" : "");
    m_status->setText(text);
}

bool TunePanel::start() {
    if (m_running) return false;
    std::vector<std::string> keyList;
    for (const QString& k : keys()) keyList.push_back(k.toStdString());
    if (keyList.empty()) {
        setMessage("Tick at least one key to search.", true);
        return false;
    }
    auto space = tune::searchSpaceOfKeys(keyList);
    if (!space) {
        setMessage(QString::fromStdString(space.error()), true);
        return false;
    }
    std::vector<pipeline::ClipEntry> clips;
    if (m_manifest->text().trimmed().isEmpty()) {
        const pipeline::Runner* runner = m_engine.runner();
        if (!runner) {
            setMessage("Open a clip first (or give a clips manifest).", true);
            return false;
        }
        if (!runner->sourceInfo().seekable || runner->sourceInfo().frameCount <= 0) {
            setMessage("A live source cannot be tuned: record it (File > Record raw stream) and tune the recording.", true);
            return false;
        }
        clips.push_back({m_engine.sourceUri(), 1.0});  // its calibration and self mask are options of the URI
    } else {
        auto loaded = pipeline::loadClipManifest(m_manifest->text().trimmed().toStdString());
        if (!loaded) {
            setMessage(QString::fromStdString(loaded.error()), true);
            return false;
        }
        clips = std::move(*loaded);
    }
    tune::TuneSettings settings;
    settings.space = *space;
    settings.objective = static_cast<tune::Objective>(m_objective->currentData().toInt());
    settings.budget = m_budget->value();
    settings.base = m_engine.config();
    settings.context = tune::clipsContext(clips);
    m_runDir = m_outDir;
    if (m_runDir.isEmpty())
        m_runDir = QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation) + "/tune/" +
                   QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss-zzz");
    settings.outDir = m_runDir.toStdString();

    m_space = settings.space;
    m_trials.clear();
    m_plot->setObjectives({});
    m_progress->setRange(0, settings.budget + 1);
    m_progress->setValue(0);
    m_stop = false;
    m_running = true;
    m_startedMs = QDateTime::currentMSecsSinceEpoch();
    setInputsEnabled(false);
    setMessage(QString("Tuning %1 keys over %2 clip(s); the base is the config in force.").arg(keyList.size()).arg(clips.size()));
    m_run = QtConcurrent::run([this, settings, clips] {
        QString error;
        bool stopped = false;
        try {
            const tune::Evaluate evaluate = tune::clipsEvaluator(clips, settings.base, settings.objective, [this] { return m_stop.load(); });
            auto result = tune::runTune(
                settings, evaluate,
                [this](const tune::Trial& t, int done, int total) {
                    QMetaObject::invokeMethod(this, [this, t, done, total] { onTrial(t, done, total); }, Qt::QueuedConnection);
                },
                [this] { return m_stop.load(); });
            if (!result) {
                error = QString::fromStdString(result.error());
            } else {
                stopped = result->stopped;
                if (!result->trials.empty())
                    if (Status s = tune::writeTuneReport(settings, *result); !s) error = QString::fromStdString(s.message());
            }
        } catch (const std::exception& e) {
            error = QString("tune failed: ") + e.what();
        } catch (...) {
            error = "tune failed: an unknown error";
        }
        QMetaObject::invokeMethod(this, [this, error, stopped] { onFinished(error, stopped); }, Qt::QueuedConnection);
    });
    return true;
}

void TunePanel::stop() {
    if (!m_running) return;
    m_stop = true;
    m_stopButton->setEnabled(false);
    setMessage("Stopping after the trial in progress...");
}

void TunePanel::onTrial(const tune::Trial& trial, int done, int total) {
    m_trials.push_back(trial);
    std::vector<double> objectives;
    for (const auto& t : m_trials) objectives.push_back(t.objective);
    m_plot->setObjectives(std::move(objectives));
    m_progress->setValue(done);
    // Each run writes a new folder, so every trial is evaluated: the ETA is the mean time per trial so far.
    const qint64 elapsedMs = QDateTime::currentMSecsSinceEpoch() - m_startedMs;
    QString eta;
    if (done > 0 && done < total) eta = QString(", about %1 s left").arg(static_cast<int>(std::ceil(elapsedMs / 1000.0 / done * (total - done))));
    const auto& best = m_trials[static_cast<std::size_t>(tune::bestTrial(m_trials))];
    m_progress->setFormat(QString("%v / %m trials") + eta);
    setMessage(QString("Trial %1 (%2): objective %3%4. Best so far: trial %5, %6.")
                   .arg(trial.index)
                   .arg(name(trial.phase))
                   .arg(number(trial.objective))
                   .arg(trial.status == tune::TrialStatus::Ok ? QString() : " (" + QString::fromStdString(trial.statusText()) + ")")
                   .arg(best.index)
                   .arg(number(best.objective)));
}

void TunePanel::onFinished(const QString& error, bool stopped) {
    m_running = false;
    setInputsEnabled(true);
    m_progress->setFormat("%v / %m trials");
    const bool haveBest = bestConfig().has_value();
    m_applyButton->setEnabled(haveBest);
    QString message;
    if (!error.isEmpty()) {
        message = error;
    } else if (m_trials.empty()) {
        message = "Stopped before the first trial.";
    } else {
        const auto& base = m_trials.front();
        const auto& best = m_trials[static_cast<std::size_t>(tune::bestTrial(m_trials))];
        message = QString("%1 %2 trials: best trial %3, objective %4 (the config in force: %5")
                      .arg(stopped ? "Stopped after" : "Done:")
                      .arg(m_trials.size())
                      .arg(best.index)
                      .arg(number(best.objective))
                      .arg(number(base.objective));
        if (std::isfinite(base.objective) && base.objective > 0 && std::isfinite(best.objective) && best.objective < base.objective)
            message += QString(", %1 % lower").arg(100.0 * (base.objective - best.objective) / base.objective, 0, 'f', 1);
        else if (best.index == base.index)
            message += ", no trial beat it";
        message += "). Report: " + m_runDir + "/report.md";
        if (!haveBest) message += " No trial scored: the clips may lack ground truth for this objective (try unsupervised).";
    }
    setMessage(message, !error.isEmpty());
    Q_EMIT finished(error.isEmpty(), message);
}

std::optional<config::PipelineConfig> TunePanel::bestConfig() const {
    if (m_trials.empty() || m_running) return std::nullopt;
    const tune::Trial& best = m_trials[static_cast<std::size_t>(tune::bestTrial(m_trials))];
    if (!std::isfinite(best.objective)) return std::nullopt;
    std::vector<param::Value> values;
    for (std::size_t i = 0; i < m_space.dimensions.size(); ++i) {
        auto v = param::parseText(m_space.dimensions[i].entry->info, best.values.at(i));
        if (!v) return std::nullopt;
        values.push_back(*v);
    }
    auto cfg = m_space.apply(m_engine.config(), values);  // only the tuned keys change: edits made meanwhile stay
    if (!cfg) return std::nullopt;
    return *cfg;
}

bool TunePanel::applyBest() {
    const auto cfg = bestConfig();
    if (!cfg) {
        setMessage("No best trial to apply yet.", true);
        return false;
    }
    const auto& best = m_trials[static_cast<std::size_t>(tune::bestTrial(m_trials))];
    return m_applyChange(*cfg, QString("apply tune best (trial %1)").arg(best.index));
}

}  // namespace parallax::ui
