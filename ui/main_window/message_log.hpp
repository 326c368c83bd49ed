#pragma once
/// MessageLog: the Messages dock. Every warning and error the window reports is kept here whole (a config file
/// with three problems shows all three, each with its file:line:column), with the time it came and its severity;
/// the status bar only shows the first line for a few seconds and points here.
#include <QWidget>

class QPlainTextEdit;
class QLabel;

namespace parallax::ui {

class MessageLog : public QWidget {
    Q_OBJECT
public:
    enum class Severity { Info, Warning, Error };
    explicit MessageLog(QWidget* parent = nullptr);
    static constexpr int kMaxEntries = 1000;  ///< the oldest go first

    void add(Severity severity, const QString& message);
    void clear();
    /// Everything kept, oldest first, one message per entry (multi-line messages stay whole).
    QStringList entries() const { return m_entries; }
    /// The newest message as it was given (no time, no severity): what a terminal is told.
    QString lastMessage() const { return m_lastMessage; }
    int warningsAndErrors() const { return m_warningsAndErrors; }

Q_SIGNALS:
    /// The number of warnings and errors changed (the dock's title shows it).
    void countChanged(int warningsAndErrors);

private:
    QPlainTextEdit* m_text = nullptr;
    QStringList m_entries;
    QString m_lastMessage;
    int m_warningsAndErrors = 0;
};

}  // namespace parallax::ui
