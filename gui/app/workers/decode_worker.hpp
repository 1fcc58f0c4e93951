#pragma once
// DecodeWorker: runs latent -> mesh decoding on one background thread with request coalescing.
// request() never blocks: it replaces any request not yet started, so while the user drags a
// slider only the newest latent is decoded. Results arrive on the GUI thread via `decoded`.
// The thread and the coalescing are LatestJobRunner's (workers/), shared with the solve worker.
#include <QObject>
#include <QString>
#include <functional>
#include <vector>

#include "demea/geometry/mesh.hpp"
#include "workers/gui_thread_mailbox.hpp"
#include "workers/latest_job_runner.hpp"

namespace demea::studio {

class DecodeWorker : public QObject {
  Q_OBJECT
 public:
  using DecodeFunction = std::function<Vertices(const std::vector<float>&)>;
  explicit DecodeWorker(DecodeFunction decode, QObject* parent = nullptr);
  ~DecodeWorker() override;  // waits for the decode in flight, drops pending requests

  // Queues a latent; a pending (not yet started) request is replaced. `tag` comes back with it.
  void request(std::vector<float> latent, long long tag = 0);
  // A request is queued, running, or its result not yet delivered on the GUI thread.
  bool busy() const;
  // Blocks up to `milliseconds` until nothing is queued or running; true if the worker went idle
  // (its result then waits for the event loop, or for deliverPending()).
  bool waitForIdle(int milliseconds) const;
  // GUI thread: emits `decoded` (or `failed`) now for every finished request not yet delivered.
  void deliverPending();
  long long decodesRun() const;       // decodes that actually ran
  long long requestsDropped() const;  // requests replaced before they started

 signals:
  void decoded(const demea::Vertices& vertices, const std::vector<float>& latent, long long tag,
               double milliseconds);
  void failed(const QString& message);

 private:
  struct Outcome {  // a decoded mesh, or the error message when `failed`
    Vertices vertices;
    std::vector<float> latent;
    long long tag = 0;
    double milliseconds = 0;
    bool failed = false;
    QString error;
  };
  void deliver(Outcome outcome);

  DecodeFunction decode_;
  GuiThreadMailbox<Outcome> outcomes_;
  LatestJobRunner runner_;  // last member: its thread stops before decode_ and outcomes_ go
};

}  // namespace demea::studio
