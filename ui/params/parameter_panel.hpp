#pragma once
/// ParameterPanel: the engine's parameter registry as widgets, one collapsible group per registry group,
/// never hand-listed. Each parameter gets a slider plus spin box (int/double, in the registry's steps;
/// odd-only windows stay odd), a check box (bool) or a combo (enum), its unit, its help as tooltip, a reset
/// button and a modified marker (differs from the reference: the loaded file, else the defaults).
/// Edits are requested, not applied: the window applies them to the engine and calls setConfig() with
/// what is in force, so a refused value springs back.
#include <QWidget>
#include <map>

#include "config/pipeline_config.hpp"
#include "config/registry.hpp"

class QLabel;
class QLineEdit;
class QSlider;

namespace parallax::ui {

class ParameterRow;

class ParameterPanel : public QWidget {
    Q_OBJECT
public:
    explicit ParameterPanel(QWidget* parent = nullptr);

    /// Shows these values (emits nothing).
    void setConfig(const config::PipelineConfig& config);
    /// Values the modified markers compare against.
    void setReference(const config::PipelineConfig& reference);
    /// A key made void by what the running frames say, not by the config (empty reason: it applies again).
    void setRuntimeReason(const std::string& key, const QString& reason);
    /// What a key comes to in the running frames, shown under its label (empty: nothing): the disparities
    /// stereo.min_range_m made the search for this camera.
    void setRuntimeNote(const std::string& key, const QString& note);
    const config::PipelineConfig& config() const { return m_config; }
    /// The row of a registry key (tests, scripting); nullptr when unknown.
    ParameterRow* row(const std::string& key) const;

Q_SIGNALS:
    /// The user changed `key`; `next` is the whole config with that change. `final` is false while a slider
    /// is being dragged (Live parameters are requested continuously, OnRelease ones only when final).
    void changeRequested(const parallax::config::PipelineConfig& next, const QString& key, bool final);

private:
    void request(const std::string& key, const param::Value& value, bool final);
    void filter(const QString& text);

    config::PipelineConfig m_config;
    config::PipelineConfig m_reference;
    std::map<std::string, ParameterRow*> m_rows;
    std::map<std::string, QWidget*> m_groups;
    std::map<std::string, QString> m_runtimeReasons;
    QLineEdit* m_search = nullptr;
};

/// One parameter: label, editor(s), unit, reset.
class ParameterRow : public QWidget {
    Q_OBJECT
public:
    ParameterRow(const config::Entry& entry, QWidget* parent);
    void show(const param::Value& value, bool modified);
    /// Greys the row while its key does nothing, with the reason first in the tooltip (empty: it applies).
    void setInactive(const QString& reason);
    bool inactive() const { return !m_inactiveReason.isEmpty(); }
    /// A small line under the row, across its width (ParameterPanel::setRuntimeNote); empty: none.
    void setNote(const QString& note);
    QString note() const;
    const config::Entry& entry() const { return m_entry; }
    /// Slider position range and the value at a position (registry steps, odd-only kept odd).
    int sliderPositions() const;
    param::Value valueAtSlider(int position) const;
    int sliderPositionOf(const param::Value& value) const;
    QWidget* editor() const { return m_editor; }
    QSlider* slider() const { return m_slider; }

Q_SIGNALS:
    void edited(const param::Value& value, bool final);
    void resetRequested();

private:
    const config::Entry& m_entry;
    QLabel* m_label = nullptr;
    QLabel* m_noteLabel = nullptr;  ///< setNote's line under the row; hidden when empty
    QString m_inactiveReason;
    bool m_modified = false;
    void updateLabel();
    QWidget* m_editor = nullptr;  ///< spin box, check box or combo
    QSlider* m_slider = nullptr;
    bool m_updating = false;
};

}  // namespace parallax::ui

Q_DECLARE_METATYPE(parallax::config::PipelineConfig)
