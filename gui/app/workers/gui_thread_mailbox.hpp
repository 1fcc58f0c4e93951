#pragma once
// GuiThreadMailbox: hands values from a worker thread to the GUI thread, in order, one delivery
// per value. A queued signal with arguments (or a queued functor) does the same, but what it
// carries is written in the worker and handed over inside Qt (uninstrumented), so
// ThreadSanitizer cannot see that the GUI thread reads it only afterwards. Here the values go
// through a std::mutex it does see, and Qt carries only an argument-less wake-up signal.
// deliverAll() hands over at once what is waiting (a wake-up that comes later finds nothing).
#include <QObject>
#include <deque>
#include <functional>
#include <mutex>
#include <utility>

namespace demea::studio {

// Lives in the GUI thread; emitted from the worker, delivered queued.
class MailboxWakeup : public QObject {
  Q_OBJECT
 signals:
  void posted();
};

template <class Value>
class GuiThreadMailbox {
 public:
  // `deliver` runs on the thread of `receiver`, which must own this mailbox (a member of it), so
  // that a delivery Qt still holds for a deleted receiver is dropped with it.
  GuiThreadMailbox(QObject* receiver, std::function<void(Value)> deliver) : deliver_(std::move(deliver)) {
    QObject::connect(&wakeup_, &MailboxWakeup::posted, receiver, [this] { deliverOne(); }, Qt::QueuedConnection);
  }

  // Any thread.
  void post(Value value) {
    {
      const std::lock_guard lock(mutex_);
      queue_.push_back(std::move(value));
    }
    emit wakeup_.posted();
  }

  // The receiver's thread: delivers every value posted so far, in order.
  void deliverAll() {
    while (deliverOne()) {
    }
  }

  // Any thread: values posted and not yet delivered.
  bool pending() const {
    const std::lock_guard lock(mutex_);
    return !queue_.empty();
  }

 private:
  bool deliverOne() {
    std::unique_lock lock(mutex_);
    if (queue_.empty()) return false;
    Value value = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    deliver_(std::move(value));
    return true;
  }

  std::function<void(Value)> deliver_;
  MailboxWakeup wakeup_;
  mutable std::mutex mutex_;
  std::deque<Value> queue_;
};

}  // namespace demea::studio
