#include "studio_application.hpp"

#include <QThread>
#include <exception>
#include <iostream>

namespace demea::studio {

bool StudioApplication::notify(QObject* receiver, QEvent* event) {
  if (!catch_exceptions_) return deliver(receiver, event);
  const char* type = receiver && receiver->metaObject() ? receiver->metaObject()->className() : "?";
  try {
    return deliver(receiver, event);
  } catch (const std::exception& e) {
    ++uncaught_;
    std::cerr << "UNCAUGHT EXCEPTION in an event handler of " << type << " (event " << event->type() << "): " << e.what()
              << std::endl;
  } catch (...) {
    ++uncaught_;
    std::cerr << "UNCAUGHT EXCEPTION (not a std::exception) in an event handler of " << type << std::endl;
  }
  return false;
}

bool StudioApplication::deliver(QObject* receiver, QEvent* event) {
  if (QThread::currentThread() != thread()) return QApplication::notify(receiver, event);
  if (event->type() != QEvent::Timer) idle_release_.noteActivity();
  if (!timing_) return QApplication::notify(receiver, event);
  const qint64 start = depth_ == 0 ? clock_.nsecsElapsed() : 0;
  ++depth_;
  const bool handled = QApplication::notify(receiver, event);
  if (--depth_ == 0) {
    const double ms = static_cast<double>(clock_.nsecsElapsed() - start) / 1e6;
    if (ms > longest_ms_) longest_ms_ = ms;
  }
  return handled;
}

void StudioApplication::startEventTiming() {
  clock_.start();
  longest_ms_ = 0;
  timing_ = true;
}

double StudioApplication::longestEventMilliseconds() const { return longest_ms_; }

}  // namespace demea::studio
