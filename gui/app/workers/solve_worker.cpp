#include "workers/solve_worker.hpp"

#include <chrono>
#include <exception>

#include "model_session.hpp"

namespace demea::studio {

SolveWorker::SolveWorker(std::shared_ptr<const ModelSession> session, QObject* parent)
    : QObject(parent),
      session_(std::move(session)),
      editor_(std::make_unique<edit::Editor>(session_->model())),
      outcomes_(this, [this](Outcome o) { deliver(std::move(o)); }) {
  qRegisterMetaType<demea::studio::PoseUpdate>("demea::studio::PoseUpdate");
}

SolveWorker::~SolveWorker() { runner_.cancel(); }

long long SolveWorker::solve(SolveRequest request) {
  const long long id = next_request_++;
  runner_.submit([this, id, request = std::move(request)](const std::atomic<bool>& cancelled) {
    try {
      runSolve(id, request, cancelled);
    } catch (const std::exception& e) {
      postFailure(id, e);
    }
  }, /*interrupt_running=*/true);
  return id;
}

long long SolveWorker::evaluate(Pose pose) {
  const long long id = next_request_++;
  runner_.submit([this, id, pose = std::move(pose)](const std::atomic<bool>&) {
    try {
      runEvaluate(id, pose);
    } catch (const std::exception& e) {
      postFailure(id, e);
    }
  }, /*interrupt_running=*/true);
  return id;
}

void SolveWorker::cancel() { runner_.cancel(); }

void SolveWorker::postFailure(long long id, const std::exception& e) {
  Outcome outcome;
  outcome.failed_request = id;
  outcome.error = QString::fromStdString(e.what());
  outcomes_.post(std::move(outcome));
}

void SolveWorker::deliver(Outcome outcome) {
  if (outcome.failed_request != 0) emit failed(outcome.failed_request, outcome.error);
  else emit updated(outcome.update);
}

void SolveWorker::publish(long long id, long long gesture, bool final, bool interrupted,
                          const edit::SolveResult& result) {
  PoseUpdate update;
  update.request = id;
  update.gesture = gesture;
  update.final = final;
  update.interrupted = interrupted;
  update.pose.latent = result.latent;
  if (result.kind != edit::SolverKind::Learned) update.pose.ed = result.ed;
  update.vertices = result.vertices;
  update.nodes = result.nodes;
  update.residual_max = result.residual_max;
  update.residual_mean = result.residual_mean;
  update.iterations = result.iterations;
  update.seconds = result.seconds;
  warm_gesture_ = gesture;
  warm_ = update.pose;
  outcomes_.post(Outcome{std::move(update), 0, {}});
}

void SolveWorker::runSolve(long long id, const SolveRequest& request, const std::atomic<bool>& cancelled) {
  const Pose start = warm_gesture_ == request.gesture && !warm_.latent.empty() ? warm_ : request.start;
  edit::SolveOptions options;
  options.learned.prior_weight = request.solver.prior_weight;
  const int total_steps = options.learned.max_iterations;
  const auto began = std::chrono::steady_clock::now();
  std::vector<float> latent = start.latent;
  int iterations = 0;
  edit::SolveResult result;
  if (request.solver.kind != edit::SolverKind::FreeED) {
    // The latent solve in slices, each warm-started from the last, each shown as it arrives.
    options.kind = edit::SolverKind::Learned;
    options.learned.max_iterations = kStepsPerUpdate;
    for (int done = 0; done < total_steps; done += kStepsPerUpdate) {
      result = editor_->solve(request.handles, latent, options);
      latent = result.latent;
      iterations += result.iterations;
      const bool converged = result.iterations < kStepsPerUpdate || done + kStepsPerUpdate >= total_steps;
      if (cancelled.load()) {
        result.iterations = iterations;
        publish(id, request.gesture, false, true, result);
        return;
      }
      if (converged) break;
      result.iterations = iterations;
      publish(id, request.gesture, false, false, result);
    }
    if (request.solver.kind == edit::SolverKind::Learned) {
      result.iterations = iterations;
      result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
      publish(id, request.gesture, true, false, result);
      return;
    }
  }
  // Free ED (on the start latent), or the hybrid's free-ED stage on the learned latent.
  options.kind = request.solver.kind;
  options.learned.max_iterations = total_steps;
  const edit::NodeTransforms* ed_start = start.ed ? &*start.ed : nullptr;
  result = editor_->solve(request.handles, latent, options, ed_start);
  result.iterations += iterations;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  publish(id, request.gesture, true, cancelled.load(), result);
}

void SolveWorker::runEvaluate(long long id, const Pose& pose) {
  PoseUpdate update = evaluate_pose(session_->model(), pose);
  update.request = id;
  outcomes_.post(Outcome{std::move(update), 0, {}});
}

PoseUpdate evaluate_pose(const Model& model, const Pose& pose) {
  PoseUpdate update;
  update.final = true;
  update.pose = pose;
  update.vertices = model.decode(pose.latent);
  update.nodes = model.has_ed_graph() ? model.deformed_nodes(pose.latent) : update.vertices;
  if (pose.ed && model.has_ed_graph() && pose.ed->num_nodes() == update.nodes.rows()) {
    update.vertices = edit::apply_node_transforms(update.vertices, update.nodes, model.mesh_template().skinning, *pose.ed);
    update.nodes = edit::transformed_nodes(update.nodes, *pose.ed);
  }
  return update;
}

}  // namespace demea::studio
