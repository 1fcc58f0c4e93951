#pragma once
// GuiThreadMailbox: hands values from a worker thread to the GUI thread, in order, one delivery
// per value. A queued signal with arguments does the same, but the arguments are copied in the
// worker and handed over inside Qt (uninstrumented), so ThreadSanitizer cannot see that the GUI
// thread reads them only afterwards; here the hand-over is a std::mutex it does see.
#include <QMetaObject>
#include <QObject>
#include <deque>
#include <functional>
#include <mutex>
#include <utility>

namespace demea::studio {

template <class Value>
class GuiThreadMailbox {
 public:
  // `deliver` runs on the thread of `receiver`, which must own this mailbox (a member of it), so
  // that a delivery Qt still holds for a deleted receiver is dropped with it.
  GuiThreadMailbox(QObject* receiver, std::function<void(Value)> deliver)
      : receiver_(receiver), deliver_(std::move(deliver)) {}

  // Any thread.
  void post(Value value) {
    {
      const std::lock_guard lock(mutex_);
      queue_.push_back(std::move(value));
    }
    QMetaObject::invokeMethod(receiver_, [this] { deliverOne(); }, Qt::QueuedConnection);
  }

 private:
  void deliverOne() {
    std::unique_lock lock(mutex_);
    if (queue_.empty()) return;
    Value value = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    deliver_(std::move(value));
  }

  QObject* receiver_;
  std::function<void(Value)> deliver_;
  std::mutex mutex_;
  std::deque<Value> queue_;
};

}  // namespace demea::studio
