#include "workers/decode_worker.hpp"

#include <chrono>
#include <exception>

namespace demea::studio {

DecodeWorker::DecodeWorker(DecodeFunction decode, QObject* parent)
    : QObject(parent), decode_(std::move(decode)), outcomes_(this, [this](Outcome o) { deliver(std::move(o)); }) {
  qRegisterMetaType<demea::Vertices>("demea::Vertices");
  qRegisterMetaType<std::vector<float>>("std::vector<float>");
}

DecodeWorker::~DecodeWorker() = default;

void DecodeWorker::request(std::vector<float> latent, long long tag) {
  runner_.submit([this, latent = std::move(latent), tag](const std::atomic<bool>&) {
    const auto start = std::chrono::steady_clock::now();
    try {
      Outcome outcome;
      outcome.vertices = decode_(latent);
      outcome.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      outcome.latent = latent;
      outcome.tag = tag;
      outcomes_.post(std::move(outcome));
    } catch (const std::exception& e) {
      Outcome outcome;
      outcome.failed = true;
      outcome.error = QString::fromStdString(e.what());
      outcomes_.post(std::move(outcome));
    }
  });
}

void DecodeWorker::deliver(Outcome outcome) {
  if (outcome.failed) emit failed(outcome.error);
  else emit decoded(outcome.vertices, outcome.latent, outcome.tag, outcome.milliseconds);
}

bool DecodeWorker::busy() const { return runner_.busy() || outcomes_.pending(); }

void DecodeWorker::deliverPending() { outcomes_.deliverAll(); }

bool DecodeWorker::waitForIdle(int milliseconds) const { return runner_.waitForIdle(milliseconds); }

long long DecodeWorker::decodesRun() const { return runner_.jobsRun(); }

long long DecodeWorker::requestsDropped() const { return runner_.jobsDropped(); }

}  // namespace demea::studio
