#include "decode_worker.hpp"

#include <chrono>
#include <exception>

namespace demea::studio {

DecodeWorker::DecodeWorker(DecodeFunction decode, QObject* parent)
    : QObject(parent), decode_(std::move(decode)) {
  qRegisterMetaType<demea::Vertices>("demea::Vertices");
  qRegisterMetaType<std::vector<float>>("std::vector<float>");
  thread_ = std::thread([this] { loop(); });
}

DecodeWorker::~DecodeWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    pending_.reset();
  }
  wake_.notify_all();
  thread_.join();
}

void DecodeWorker::request(std::vector<float> latent, long long tag) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_) ++dropped_;
    pending_.emplace(std::move(latent), tag);
  }
  wake_.notify_one();
}

bool DecodeWorker::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || pending_.has_value();
}

bool DecodeWorker::waitForIdle(int milliseconds) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return idle_.wait_for(lock, std::chrono::milliseconds(milliseconds),
                        [this] { return !running_ && !pending_.has_value(); });
}

long long DecodeWorker::decodesRun() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return decodes_;
}

long long DecodeWorker::requestsDropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

void DecodeWorker::loop() {
  for (;;) {
    std::pair<std::vector<float>, long long> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || pending_.has_value(); });
      if (stop_) return;
      job = std::move(*pending_);
      pending_.reset();
      running_ = true;
    }
    const auto start = std::chrono::steady_clock::now();
    try {
      Vertices vertices = decode_(job.first);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      emit decoded(vertices, job.first, job.second, ms);
    } catch (const std::exception& e) {
      emit failed(QString::fromStdString(e.what()));
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = false;
      ++decodes_;
    }
    idle_.notify_all();
  }
}

}  // namespace demea::studio
