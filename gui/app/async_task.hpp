#pragma once
// Runs engine work (encoding, batch decoding, evaluation, export) on its own thread so that the UI
// thread never waits for the model. The result or the error message comes back on the GUI thread,
// and only while `context` still exists.
#include <QApplication>
#include <QPointer>
#include <QString>
#include <QThread>
#include <exception>
#include <functional>
#include <memory>

namespace demea::studio {

template <class Result>
void run_in_background(QObject* context, std::function<Result()> work, std::function<void(Result)> done,
                       std::function<void(const QString&)> failed) {
  QPointer<QObject> guard(context);
  QThread* thread = QThread::create([guard, work = std::move(work), done = std::move(done),
                                     failed = std::move(failed)] {
    try {
      auto result = std::make_shared<Result>(work());
      QMetaObject::invokeMethod(qApp, [guard, done, result] { if (guard) done(std::move(*result)); });
    } catch (const std::exception& e) {
      const QString message = QString::fromStdString(e.what());
      QMetaObject::invokeMethod(qApp, [guard, failed, message] { if (guard) failed(message); });
    }
  });
  QObject::connect(thread, &QThread::finished, thread, &QObject::deleteLater);
  thread->start();
}

}  // namespace demea::studio
