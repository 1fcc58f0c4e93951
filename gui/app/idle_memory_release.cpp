#include "idle_memory_release.hpp"

#include <algorithm>

#include "demea/core/process.hpp"

namespace demea::studio {

IdleMemoryRelease::IdleMemoryRelease(QObject* parent) : QObject(parent) {
  timer_.setSingleShot(true);
  connect(&timer_, &QTimer::timeout, this, &IdleMemoryRelease::releaseIfIdle);
}

void IdleMemoryRelease::noteActivity() {
  since_activity_.start();
  // Started once per burst, not per event: the timer checks on expiry whether the burst is over.
  if (!timer_.isActive()) timer_.start(delay_ms_);
}

void IdleMemoryRelease::setDelay(int milliseconds) {
  delay_ms_ = std::max(0, milliseconds);
  if (timer_.isActive()) timer_.start(delay_ms_);
}

void IdleMemoryRelease::releaseIfIdle() {
  const qint64 idle_ms = since_activity_.elapsed();
  if (idle_ms < delay_ms_) {
    timer_.start(static_cast<int>(delay_ms_ - idle_ms));
    return;
  }
  release_free_memory();
  ++releases_;
  emit released();
}

}  // namespace demea::studio
