#pragma once
// SolveWorker: every editing solve and every pose evaluation runs here, on one background thread
// (LatestJobRunner): a newer request supersedes an older one at the older one's next safe point,
// cancel() stops the solve in flight, and each result comes back on the GUI thread together with
// the pose (latent and free-ED transforms) its mesh and graph belong to. Solves of one drag (one
// gesture) warm-start from the previous result. Needs the engine's model library.
#include <QObject>
#include <QString>
#include <memory>
#include <optional>

#include "demea/edit/editor.hpp"
#include "editing/edit_state.hpp"
#include "workers/gui_thread_mailbox.hpp"
#include "workers/latest_job_runner.hpp"

namespace demea::studio {

class ModelSession;

struct SolveRequest {
  long long gesture = 0;  // requests of one drag share it and warm-start from each other
  std::vector<edit::Handle> handles;  // pins with their held positions
  Pose start;                         // used when the gesture has no result yet
  SolverSettings solver;
};

// A solve's progress or result, or an evaluated pose.
struct PoseUpdate {
  long long request = 0, gesture = 0;
  bool final = false;        // true: converged or out of iterations; false: more to come or stopped
  bool interrupted = false;  // stopped early by a newer request or cancel()
  Pose pose;                 // what vertices and nodes belong to
  Vertices vertices, nodes;
  double residual_max = 0, residual_mean = 0, seconds = 0;
  int iterations = 0;
};

// The mesh and graph of a pose: decode, then the pose's free-ED transforms (any thread).
PoseUpdate evaluate_pose(const Model& model, const Pose& pose);

class SolveWorker : public QObject {
  Q_OBJECT
 public:
  // Learned steps between two intermediate results.
  static constexpr int kStepsPerUpdate = 4;

  explicit SolveWorker(std::shared_ptr<const ModelSession> session, QObject* parent = nullptr);
  ~SolveWorker() override;

  // Both return the request's number, which comes back in PoseUpdate::request.
  long long solve(SolveRequest request);
  // The mesh and graph of a pose (decode, then its free-ED transforms), in order with the solves.
  long long evaluate(Pose pose);
  void cancel();
  // A request is queued, running, or its updates not yet delivered on the GUI thread.
  bool busy() const { return runner_.busy() || outcomes_.pending(); }
  // Blocks up to `milliseconds` until nothing is queued or running (updates may wait for delivery).
  bool waitForIdle(int milliseconds) const { return runner_.waitForIdle(milliseconds); }
  // GUI thread: emits `updated` (or `failed`) now for everything finished and not yet delivered.
  void deliverPending() { outcomes_.deliverAll(); }
  long long latestRequest() const { return next_request_ - 1; }

 signals:
  void updated(const demea::studio::PoseUpdate& update);
  void failed(long long request, const QString& message);

 private:
  void runSolve(long long id, const SolveRequest& request, const std::atomic<bool>& cancelled);
  void runEvaluate(long long id, const Pose& pose);
  void publish(long long id, long long gesture, bool final, bool interrupted, const edit::SolveResult& result);
  struct Outcome {  // an update, or the error message of request `failed_request`
    PoseUpdate update;
    long long failed_request = 0;
    QString error;
  };
  void postFailure(long long id, const std::exception& e);
  void deliver(Outcome outcome);

  std::shared_ptr<const ModelSession> session_;
  std::unique_ptr<edit::Editor> editor_;  // worker thread only
  long long next_request_ = 1;
  long long warm_gesture_ = -1;  // worker thread only: the gesture warm_ belongs to
  Pose warm_;
  GuiThreadMailbox<Outcome> outcomes_;
  LatestJobRunner runner_;  // last: its thread stops before the members above go
};

}  // namespace demea::studio

Q_DECLARE_METATYPE(demea::studio::PoseUpdate)
