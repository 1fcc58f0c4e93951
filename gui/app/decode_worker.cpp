#include "decode_worker.hpp"

#include <chrono>
#include <exception>

namespace demea::studio {

DecodeWorker::DecodeWorker(DecodeFunction decode, QObject* parent)
    : QObject(parent), decode_(std::move(decode)) {
  qRegisterMetaType<demea::Vertices>("demea::Vertices");
  qRegisterMetaType<std::vector<float>>("std::vector<float>");
}

DecodeWorker::~DecodeWorker() = default;

void DecodeWorker::request(std::vector<float> latent, long long tag) {
  runner_.submit([this, latent = std::move(latent), tag](const std::atomic<bool>&) {
    const auto start = std::chrono::steady_clock::now();
    try {
      Vertices vertices = decode_(latent);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      emit decoded(vertices, latent, tag, ms);
    } catch (const std::exception& e) {
      emit failed(QString::fromStdString(e.what()));
    }
  });
}

bool DecodeWorker::busy() const { return runner_.busy(); }

bool DecodeWorker::waitForIdle(int milliseconds) const { return runner_.waitForIdle(milliseconds); }

long long DecodeWorker::decodesRun() const { return runner_.jobsRun(); }

long long DecodeWorker::requestsDropped() const { return runner_.jobsDropped(); }

}  // namespace demea::studio
