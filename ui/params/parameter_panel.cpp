#include "params/parameter_panel.hpp"

#include <QAbstractSpinBox>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QKeySequence>
#include <QLabel>
#include <QLineEdit>
#include <QPalette>
#include <QScrollArea>
#include <QSlider>
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>
#include <cmath>

namespace parallax::ui {
namespace {

constexpr int kMaxSliderPositions = 1000;  ///< continuous doubles are sampled this finely

/// A range usable by a slider: registry ranges of "anything" are bounded for the widget only.
std::pair<double, double> sliderRange(const param::Info& info) {
    const double lo = info.min == std::numeric_limits<double>::lowest() ? -1e6 : info.min;
    const double hi = info.max == std::numeric_limits<double>::max() ? 1e6 : info.max;
    return {lo, hi};
}

double asDouble(const param::Value& v) {
    if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
    if (const auto* d = std::get_if<double>(&v)) return *d;
    return 0;
}

/// How the editors share the keyboard and the wheel with the window:
/// - wheel events reach an editor only when it has the focus: scrolling the panel over a slider, spin box or combo
///   must move the panel, never silently change a parameter (the event goes on to the scroll area);
/// - Undo and Redo are the window's even while a spin box has the focus (its text field would take Ctrl+Z for itself
///   and undo keystrokes that were never applied).
class EditorGuard : public QObject {
public:
    using QObject::QObject;
    bool eventFilter(QObject* watched, QEvent* event) override {
        if (event->type() == QEvent::Wheel)
            if (auto* w = qobject_cast<QWidget*>(watched); w && !w->hasFocus()) {
                event->ignore();  // not accepted: QApplication passes it on to the parents
                return true;      // and the editor never sees it
            }
        if (event->type() == QEvent::ShortcutOverride) {
            auto* key = static_cast<QKeyEvent*>(event);
            if (key->matches(QKeySequence::Undo) || key->matches(QKeySequence::Redo)) {
                event->ignore();  // not claimed by the editor: the window's Undo/Redo shortcut fires
                return true;
            }
            // The arrows, Home and End step through the clip everywhere else; a focused number editor keeps them (a
            // check box or a list has no use for them: there they step the clip too).
            const bool numberEditor = qobject_cast<QAbstractSpinBox*>(watched) || qobject_cast<QAbstractSlider*>(watched);
            if (numberEditor) switch (key->key()) {
                case Qt::Key_Left:
                case Qt::Key_Right:
                case Qt::Key_Up:
                case Qt::Key_Down:
                case Qt::Key_Home:
                case Qt::Key_End:
                case Qt::Key_PageUp:
                case Qt::Key_PageDown:
                    if (key->modifiers() == Qt::NoModifier || key->modifiers() == Qt::KeypadModifier) {
                        event->accept();
                        return true;
                    }
                    break;
                default: break;
            }
        }
        return QObject::eventFilter(watched, event);
    }
};

}  // namespace

ParameterRow::ParameterRow(const config::Entry& entry, QWidget* parent) : QWidget(parent), m_entry(entry) {
    const param::Info& info = entry.info;
    // The label and the editors on one line; a runtime note (setNote) under them, across the whole row: in the
    // label's column it wrapped "Number of disparities" to five lines.
    auto* rows = new QVBoxLayout(this);
    rows->setContentsMargins(0, 0, 0, 0);
    rows->setSpacing(0);
    auto* layout = new QHBoxLayout();
    layout->setContentsMargins(0, 0, 0, 0);
    rows->addLayout(layout);
    m_label = new QLabel(QString::fromStdString(info.label), this);
    // Wraps instead of setting the panel's width: at 1024x700 long labels left no room for the editors.
    m_label->setWordWrap(true);
    m_label->setMinimumWidth(90);
    m_label->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Preferred);
    const QString tip = QString::fromStdString(info.key + ": " + info.help);
    setToolTip(tip);
    layout->addWidget(m_label, 2);  // a wide panel widens the label too (wrapped only when narrow)
    m_noteLabel = new QLabel(this);  // after m_label: the row's first QLabel child stays its label
    m_noteLabel->setObjectName("note");
    m_noteLabel->setWordWrap(true);
    QFont small = m_noteLabel->font();
    if (small.pointSizeF() > 0)
        small.setPointSizeF(small.pointSizeF() * 0.9);
    else
        small.setPixelSize(std::max(8, small.pixelSize() * 9 / 10));  // a font sized in pixels
    m_noteLabel->setFont(small);
    // The text's own colour a little faded, in the active and inactive window; a disabled row greys it as it does
    // the label.
    QPalette quieter = m_noteLabel->palette();
    for (const QPalette::ColorGroup group : {QPalette::Active, QPalette::Inactive}) {
        QColor text = quieter.color(group, QPalette::WindowText);
        text.setAlphaF(0.7);
        quieter.setColor(group, QPalette::WindowText, text);
    }
    m_noteLabel->setPalette(quieter);
    m_noteLabel->hide();
    rows->addWidget(m_noteLabel);
    const QString unit = info.unit.empty() ? QString() : " " + QString::fromStdString(info.unit);
    switch (info.type) {
        case param::Type::Bool: {
            auto* box = new QCheckBox(this);
            connect(box, &QCheckBox::toggled, this, [this](bool on) {
                if (!m_updating) Q_EMIT edited(param::Value(on), true);
            });
            m_editor = box;
            layout->addWidget(box, 3);
            break;
        }
        case param::Type::Enum: {
            auto* combo = new QComboBox(this);
            for (const auto& c : info.choices) combo->addItem(QString::fromStdString(c));
            // Sized by a few characters, not by its longest choice ("normalized_response" widened the whole panel).
            combo->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
            combo->setMinimumContentsLength(8);
            connect(combo, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
                if (!m_updating && i >= 0) Q_EMIT edited(param::Value(m_entry.info.choices[static_cast<std::size_t>(i)]), true);
            });
            m_editor = combo;
            layout->addWidget(combo, 3);
            break;
        }
        case param::Type::Int:
        case param::Type::Double: {
            m_slider = new QSlider(Qt::Horizontal, this);
            m_slider->setRange(0, sliderPositions() - 1);
            m_slider->setMinimumWidth(60);  // still a usable slider in the narrowest panel
            layout->addWidget(m_slider, 3);
            const auto [lo, hi] = sliderRange(info);
            if (info.type == param::Type::Int) {
                auto* spin = new QSpinBox(this);
                spin->setRange(static_cast<int>(std::max(lo, -2e9)), static_cast<int>(std::min(hi, 2e9)));
                spin->setSingleStep(info.odd ? 2 : std::max(1, static_cast<int>(info.step)));
                spin->setSuffix(unit);
                connect(spin, qOverload<int>(&QSpinBox::valueChanged), this, [this](int v) {
                    if (!m_updating) Q_EMIT edited(param::Value(static_cast<long long>(v)), true);
                });
                m_editor = spin;
            } else {
                auto* spin = new QDoubleSpinBox(this);
                spin->setRange(lo, hi);
                const double step = info.step > 0 ? info.step : (hi - lo) / 100.0;
                spin->setSingleStep(step);
                spin->setDecimals(step >= 1 ? 1 : std::min(6, static_cast<int>(std::ceil(-std::log10(step))) + 1));
                spin->setSuffix(unit);
                connect(spin, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double v) {
                    if (!m_updating) Q_EMIT edited(param::Value(v), true);
                });
                m_editor = spin;
            }
            m_editor->setMinimumWidth(90);
            m_editor->setMaximumWidth(130);  // a spin box sizes itself for its whole range (-1e6 .. 1e6 with 6 decimals)
            layout->addWidget(m_editor);
            connect(m_slider, &QSlider::valueChanged, this, [this](int pos) {
                if (!m_updating) Q_EMIT edited(valueAtSlider(pos), !m_slider->isSliderDown());
            });
            connect(m_slider, &QSlider::sliderReleased, this, [this] { Q_EMIT edited(valueAtSlider(m_slider->value()), true); });
            break;
        }
    }
    m_editor->setToolTip(tip);
    // Typing a number applies it once, on Enter or when the focus leaves (not 1, 12, 128 as it is typed: three
    // reconfigurations and three undo steps); the wheel changes nothing the user has not clicked into; Ctrl+Z is the
    // window's.
    if (auto* spin = qobject_cast<QAbstractSpinBox*>(m_editor)) spin->setKeyboardTracking(false);
    auto* guard = new EditorGuard(this);
    for (QWidget* w : {m_editor, static_cast<QWidget*>(m_slider)})
        if (w) {
            w->setFocusPolicy(Qt::StrongFocus);
            w->installEventFilter(guard);
        }
    auto* reset = new QToolButton(this);
    reset->setText("↺");
    reset->setToolTip("Reset " + QString::fromStdString(info.key) + " to its default (" + QString::fromStdString(param::toText(entry.defaultValue)) + ")");
    connect(reset, &QToolButton::clicked, this, &ParameterRow::resetRequested);
    layout->addWidget(reset);
}

int ParameterRow::sliderPositions() const {
    const param::Info& info = m_entry.info;
    const auto [lo, hi] = sliderRange(info);
    if (info.type == param::Type::Int) {
        const double step = info.odd ? 2.0 : std::max(1.0, info.step);
        return static_cast<int>(std::min<double>(kMaxSliderPositions, std::floor((hi - lo) / step) + 1));
    }
    if (info.step > 0) return static_cast<int>(std::min<double>(kMaxSliderPositions, std::floor((hi - lo) / info.step + 1e-9) + 1));
    return kMaxSliderPositions;
}

param::Value ParameterRow::valueAtSlider(int position) const {
    const param::Info& info = m_entry.info;
    const auto [lo, hi] = sliderRange(info);
    const int n = sliderPositions();
    if (info.type == param::Type::Int) {
        const double step = info.odd ? 2.0 : std::max(1.0, info.step);
        long long start = static_cast<long long>(std::ceil(lo));
        if (info.odd && start % 2 == 0) ++start;  // the first odd value in range
        const double exact = n >= std::floor((hi - lo) / step) + 1 ? start + position * step : lo + (hi - lo) * position / (n - 1);
        long long v = std::llround(exact);
        if (info.odd && v % 2 == 0) ++v;
        return v;
    }
    const double v = info.step > 0 && n < kMaxSliderPositions ? lo + position * info.step : lo + (hi - lo) * position / (n - 1);
    return std::min(hi, v);
}

int ParameterRow::sliderPositionOf(const param::Value& value) const {
    // The position whose value is nearest (positions are monotonic, so a binary search).
    const double target = asDouble(value);
    int a = 0, b = sliderPositions() - 1;
    while (a < b) {
        const int mid = (a + b) / 2;
        if (asDouble(valueAtSlider(mid)) < target) a = mid + 1;
        else b = mid;
    }
    if (a > 0 && std::abs(asDouble(valueAtSlider(a - 1)) - target) <= std::abs(asDouble(valueAtSlider(a)) - target)) --a;
    return a;
}

void ParameterRow::setInactive(const QString& reason) {
    if (reason == m_inactiveReason) return;
    m_inactiveReason = reason;
    const QString tip = QString::fromStdString(m_entry.info.key + ": " + m_entry.info.help);
    const QString shown = reason.isEmpty() ? tip : "Does nothing now: " + reason + "\n" + tip;
    setToolTip(shown);
    // A disabled editor still shows its own tooltip: it must say why too.
    if (m_editor) m_editor->setToolTip(shown);
    if (m_slider) m_slider->setToolTip(shown);
    m_label->setEnabled(reason.isEmpty());
    m_noteLabel->setEnabled(reason.isEmpty());
    if (m_editor) m_editor->setEnabled(reason.isEmpty());
    if (m_slider) m_slider->setEnabled(reason.isEmpty());
}

void ParameterRow::show(const param::Value& value, bool modified) {
    m_updating = true;
    if (auto* box = qobject_cast<QCheckBox*>(m_editor)) box->setChecked(std::get<bool>(value));
    if (auto* combo = qobject_cast<QComboBox*>(m_editor)) combo->setCurrentText(QString::fromStdString(std::get<std::string>(value)));
    if (auto* spin = qobject_cast<QSpinBox*>(m_editor)) spin->setValue(static_cast<int>(std::get<long long>(value)));
    if (auto* spin = qobject_cast<QDoubleSpinBox*>(m_editor)) spin->setValue(std::get<double>(value));
    if (m_slider && !m_slider->isSliderDown()) m_slider->setValue(sliderPositionOf(value));
    QFont f = m_label->font();
    f.setBold(modified);
    m_label->setFont(f);
    m_modified = modified;
    updateLabel();
    m_updating = false;
}

void ParameterRow::setNote(const QString& note) {
    if (note == m_noteLabel->text()) return;
    m_noteLabel->setText(note);
    m_noteLabel->setVisible(!note.isEmpty());
}

QString ParameterRow::note() const {
    return m_noteLabel->text();
}

void ParameterRow::updateLabel() {
    // The modified marker stays last, where it is looked for.
    m_label->setText(QString::fromStdString(m_entry.info.label) + (m_modified ? " •" : ""));
}

ParameterPanel::ParameterPanel(QWidget* parent) : QWidget(parent) {
    qRegisterMetaType<parallax::config::PipelineConfig>();
    auto* outer = new QVBoxLayout(this);
    outer->setContentsMargins(2, 2, 2, 2);
    m_search = new QLineEdit(this);
    m_search->setPlaceholderText("Filter parameters (key, label or help)");
    m_search->setClearButtonEnabled(true);
    outer->addWidget(m_search);
    connect(m_search, &QLineEdit::textChanged, this, &ParameterPanel::filter);
    auto* scroll = new QScrollArea(this);
    scroll->setWidgetResizable(true);
    setMinimumWidth(340);  // a row's label (wrapped), slider, number and reset button stay visible
    auto* content = new QWidget(scroll);
    auto* column = new QVBoxLayout(content);
    const auto& registry = config::Registry::instance();
    for (const std::string& group : registry.groups()) {
        auto* box = new QGroupBox(QString::fromStdString(group), content);
        box->setCheckable(false);
        auto* rows = new QVBoxLayout(box);
        rows->setSpacing(1);
        for (const auto& e : registry.entries()) {
            if (e.info.group() != group) continue;
            auto* row = new ParameterRow(e, box);
            rows->addWidget(row);
            m_rows[e.info.key] = row;
            const std::string key = e.info.key;
            connect(row, &ParameterRow::edited, this, [this, key](const param::Value& v, bool final) { request(key, v, final); });
            connect(row, &ParameterRow::resetRequested, this, [this, key] { request(key, config::Registry::instance().find(key)->defaultValue, true); });
        }
        column->addWidget(box);
        m_groups[group] = box;
    }
    column->addStretch(1);
    scroll->setWidget(content);
    outer->addWidget(scroll, 1);
    setConfig(m_config);
}

ParameterRow* ParameterPanel::row(const std::string& key) const {
    const auto it = m_rows.find(key);
    return it == m_rows.end() ? nullptr : it->second;
}

void ParameterPanel::setConfig(const config::PipelineConfig& config) {
    m_config = config;
    for (const auto& [key, row] : m_rows) {
        const auto& e = row->entry();
        row->show(e.get(config), e.get(config) != e.get(m_reference));
        // From the registry's appliesWhen, or what the running frames say (a telemetry speed overrides the manual one).
        const auto reason = config::Registry::instance().inactiveReason(e, config);
        const auto runtime = m_runtimeReasons.find(key);
        row->setInactive(reason ? QString::fromStdString(*reason) : runtime != m_runtimeReasons.end() ? runtime->second : QString());
    }
}

void ParameterPanel::setRuntimeReason(const std::string& key, const QString& reason) {
    const auto it = m_runtimeReasons.find(key);
    if (reason.isEmpty() ? it == m_runtimeReasons.end() : (it != m_runtimeReasons.end() && it->second == reason)) return;
    if (reason.isEmpty()) m_runtimeReasons.erase(key);
    else m_runtimeReasons[key] = reason;
    // Only this row: refreshing every row would overwrite a number being typed into another spin box.
    const auto row = m_rows.find(key);
    if (row == m_rows.end()) return;
    const auto configReason = config::Registry::instance().inactiveReason(row->second->entry(), m_config);
    row->second->setInactive(configReason ? QString::fromStdString(*configReason) : reason);
}

void ParameterPanel::setRuntimeNote(const std::string& key, const QString& note) {
    if (const auto row = m_rows.find(key); row != m_rows.end()) row->second->setNote(note);
}

void ParameterPanel::setReference(const config::PipelineConfig& reference) {
    m_reference = reference;
    setConfig(m_config);
}

void ParameterPanel::request(const std::string& key, const param::Value& value, bool final) {
    const config::Entry* e = config::Registry::instance().find(key);
    if (!e) return;
    if (e->info.apply == param::Apply::OnRelease && !final) return;  // rebuilt only when the slider is let go
    config::PipelineConfig next = m_config;
    if (!config::Registry::instance().setCoerced(next, key, value)) return;
    if (e->get(next) == e->get(m_config) && !final) return;
    Q_EMIT changeRequested(next, QString::fromStdString(key), final);
}

void ParameterPanel::filter(const QString& text) {
    for (const auto& [group, box] : m_groups) {
        bool any = false;
        for (const auto& [key, row] : m_rows) {
            if (row->entry().info.group() != group) continue;
            const auto& info = row->entry().info;
            const bool match = text.isEmpty() || QString::fromStdString(info.key).contains(text, Qt::CaseInsensitive) ||
                               QString::fromStdString(info.label).contains(text, Qt::CaseInsensitive) ||
                               QString::fromStdString(info.help).contains(text, Qt::CaseInsensitive);
            row->setVisible(match);
            any = any || match;
        }
        box->setVisible(any);
    }
}

}  // namespace parallax::ui
