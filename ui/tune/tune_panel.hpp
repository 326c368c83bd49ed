#pragma once
/// TunePanel: the desk's Tune dock. Pick registry keys, an objective and a budget; the tuner (the same runTune as
/// `parallax-cli tune`) runs off the GUI thread over the open clip or a clips manifest, with progress, an ETA and a
/// live plot of each trial and the best so far; Apply best sets the tuned keys in the config in force as one undoable
/// step. Each run keeps its trials.csv, best.yaml and report.md in a folder of its own (shown when it finishes).
#include <QFuture>
#include <QWidget>
#include <atomic>
#include <functional>
#include <optional>
#include <vector>

#include "config/pipeline_config.hpp"
#include "tune/tuner.hpp"

class QComboBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace parallax::ui {

class EngineBridge;

/// Each trial's objective as a dot and the best so far as a staircase (log scale when the values span decades).
class TunePlot : public QWidget {
    Q_OBJECT
public:
    explicit TunePlot(QWidget* parent = nullptr);
    void setObjectives(std::vector<double> objectives);
    const std::vector<double>& objectives() const { return m_objectives; }
    QSize sizeHint() const override { return {320, 160}; }

protected:
    void paintEvent(QPaintEvent* e) override;

private:
    std::vector<double> m_objectives;
};

class TunePanel : public QWidget {
    Q_OBJECT
public:
    /// applyChange: how a config is put in force as one undoable step (MainWindow::applyChange).
    using ApplyChange = std::function<bool(const config::PipelineConfig&, const QString&)>;
    TunePanel(EngineBridge& engine, ApplyChange applyChange, QWidget* parent = nullptr);
    ~TunePanel() override;  ///< stops a running search and waits for it

    void setKeys(const QStringList& keys);
    QStringList keys() const;  ///< the checked keys
    void setObjective(tune::Objective objective);
    void setBudget(int trials);
    /// A clips manifest to tune over; empty: the open clip.
    void setManifest(const QString& path);
    /// Where the next run writes trials.csv, best.yaml and report.md (default: a new folder in the app's data folder).
    void setOutDir(const QString& dir);

    /// Starts the search; false (with the reason shown) when it cannot: nothing chosen, a live source, a bad manifest.
    bool start();
    void stop();
    bool running() const { return m_running; }
    const std::vector<tune::Trial>& trials() const { return m_trials; }
    const TunePlot* plot() const { return m_plot; }
    QString lastOutDir() const { return m_runDir; }
    /// The config in force with the tuned keys at the best trial's values (nullopt before a finished trial).
    std::optional<config::PipelineConfig> bestConfig() const;
    bool applyBest();

Q_SIGNALS:
    void finished(bool ok, QString message);

private:
    void onTrial(const tune::Trial& trial, int done, int total);
    void onFinished(const QString& error, bool stopped);
    void fillKeyList();
    void setMessage(const QString& text, bool isError = false);
    void setInputsEnabled(bool enabled);  ///< off while a search runs (Stop the other way round)

    EngineBridge& m_engine;
    ApplyChange m_applyChange;
    QLineEdit* m_filter = nullptr;
    QListWidget* m_keys = nullptr;
    QComboBox* m_objective = nullptr;
    QSpinBox* m_budget = nullptr;
    QLineEdit* m_manifest = nullptr;
    QPushButton* m_startButton = nullptr;
    QPushButton* m_stopButton = nullptr;
    QPushButton* m_applyButton = nullptr;
    QProgressBar* m_progress = nullptr;
    TunePlot* m_plot = nullptr;
    QLabel* m_status = nullptr;

    QString m_outDir, m_runDir;
    std::atomic<bool> m_stop{false};
    bool m_running = false;
    QFuture<void> m_run;
    tune::SearchSpace m_space;  ///< of the last run
    std::vector<tune::Trial> m_trials;
    qint64 m_startedMs = 0;
};

}  // namespace parallax::ui
