#include "main_window/message_log.hpp"

#include <QDateTime>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QVBoxLayout>

namespace parallax::ui {

MessageLog::MessageLog(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(2, 2, 2, 2);
    m_text = new QPlainTextEdit(this);
    m_text->setReadOnly(true);
    m_text->setLineWrapMode(QPlainTextEdit::WidgetWidth);
    m_text->setPlaceholderText("Warnings and errors appear here, whole, as they come.");
    m_text->setMaximumBlockCount(kMaxEntries * 4);  // an error every frame must not grow it without end
    layout->addWidget(m_text, 1);
    auto* clearButton = new QPushButton("Clear", this);
    connect(clearButton, &QPushButton::clicked, this, &MessageLog::clear);
    layout->addWidget(clearButton, 0, Qt::AlignRight);
}

void MessageLog::add(Severity severity, const QString& message) {
    const char* label = severity == Severity::Error ? "error" : severity == Severity::Warning ? "warning" : "info";
    const QString entry = QDateTime::currentDateTime().toString("HH:mm:ss") + "  " + label + ": " + message;
    m_entries << entry;
    m_lastMessage = message;
    if (m_entries.size() > kMaxEntries) m_entries.removeFirst();
    m_text->appendPlainText(entry);
    if (severity != Severity::Info) Q_EMIT countChanged(++m_warningsAndErrors);
}

void MessageLog::clear() {
    m_entries.clear();
    m_lastMessage.clear();
    m_text->clear();
    m_warningsAndErrors = 0;
    Q_EMIT countChanged(0);
}

}  // namespace parallax::ui
