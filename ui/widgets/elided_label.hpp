#pragma once
/// ElidedLabel: a one-line label that shortens its text with an ellipsis to the width it is given, rather than
/// pushing its neighbours out of a status bar or widening the window (at 1000 px the status line was cut mid-word).
/// While shortened, the whole text is its tooltip. Give it text with setFullText: QLabel::setText is not virtual, and
/// what it sets would stand only until the next resize.
#include <QLabel>
#include <QString>

namespace parallax::ui {

class ElidedLabel : public QLabel {
    Q_OBJECT
public:
    explicit ElidedLabel(QWidget* parent = nullptr);
    /// The whole text; what shows is as much of it as the width allows.
    void setFullText(const QString& text);
    QString fullText() const { return m_fullText; }
    bool elided() const { return text() != m_fullText; }
    QSize sizeHint() const override;
    QSize minimumSizeHint() const override;

protected:
    void resizeEvent(QResizeEvent* event) override;
    void changeEvent(QEvent* event) override;  ///< a new font or style measures the text again

private:
    void elide();
    QString m_fullText;
};

}  // namespace parallax::ui
