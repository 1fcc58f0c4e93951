// --monkey mode of demea-studio (issue 31): N random user actions on the real main window, with
// the dialogs they open answered at random (monkey/dialog_answerer), and after every action the
// checks: no crash (a handler names the action), no event-loop block over the limit (a watchdog
// thread), no exception escaping an event handler, the view showing the decode of the edit's pose
// and the sliders its latent, no file written outside the chosen folders, and the resident set's
// floor not rising (the soak's rule). --monkey-restore is the start after a killed run: it answers
// the crash-recovery offer with Restore and prints what it restored.
#include "studio_cli.hpp"

#include <iostream>
#include <map>

#if DEMEA_STUDIO_WITH_MODEL
#include <QApplication>
#include <QCryptographicHash>
#include <QElapsedTimer>
#include <QTimer>
#include <QUndoStack>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numeric>
#include <random>
#include <string>

#include "editing/edit_controller.hpp"
#include "editing/session_file.hpp"
#include "editing/session_manager.hpp"
#include "event_wait.hpp"
#include "main_window.hpp"
#include "memory_floor.hpp"
#include "model_session.hpp"
#include "monkey/dialog_answerer.hpp"
#include "monkey/monkey_actions.hpp"
#include "monkey/monkey_guard.hpp"
#include "monkey/monkey_sandbox.hpp"
#include "panels/latent_panel.hpp"
#include "studio_application.hpp"
#include "views/comparison_window.hpp"
#include "views/mesh_view.hpp"
#include "workers/async_task.hpp"
#include "workers/decode_worker.hpp"
#include "workers/polled_job.hpp"
#include "demea/core/install_paths.hpp"
#include "demea/nn/tensor_memory.hpp"
#endif

namespace demea::studio {

#if DEMEA_STUDIO_WITH_MODEL
namespace {

long long monotonic_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool idle_now(MainWindow& window) {
  if (QApplication::activeModalWidget()) return false;
  if (window.decodeWorker() && window.decodeWorker()->busy()) return false;
  if (window.editController() && window.editController()->busy()) return false;
  if (background_tasks_running() > 0 || window.encodingImages()) return false;
  for (PolledJob* job : window.findChildren<PolledJob*>())
    if (job->running()) return false;
  return true;
}

bool wait_for_idle(MainWindow& window, int ms) {
  const bool idle = wait_until([&] { return idle_now(window); }, ms);
  QApplication::processEvents();  // results delivered as the last task ended
  return idle && idle_now(window);
}

// What a restore after a crash would bring back, as a digest: the session (bundle, edit,
// keyframes; the camera left out) and the undo history as the autosave holds them; "none" when
// nothing is to be recovered (no model, or the edit is where it was saved or opened).
std::string state_digest(MainWindow& window) {
  EditController* edit = window.editController();
  if (!edit || !edit->active() || edit->undoStack()->isClean()) return "none";
  nlohmann::json j = session_to_json(window.sessionManager()->current());
  j.erase("camera");
  j["history"] = history_to_json(window.sessionManager()->history());
  return QCryptographicHash::hash(QByteArray::fromStdString(j.dump()), QCryptographicHash::Sha256).toHex().left(16).toStdString();
}

// The decode check: the view shows what the edit's pose decodes to, and the sliders its latent.
// Empty when it holds (or there is no model to check, or the view shows a test sample's truth on
// purpose, which the edit knows of), else what differs.
std::string decode_mismatch(MainWindow& window) {
  EditController* edit = window.editController();
  if (!window.hasModel() || !edit->active() || !window.view()->hasMesh()) return {};
  if (edit->showsTruth()) {
    const Vertices& shown = window.view()->positions();
    const Vertices& truth = edit->shownTruth();
    if (shown.rows() != truth.rows() || shown.cols() != truth.cols() || shown != truth)
      return "the edit says the view shows a test sample's truth, but it shows something else";
    return {};
  }
  const Pose& pose = edit->state().pose();
  if (edit->shownPose() != pose) return "the view shows another pose than the edit's";
  const Vertices expected = evaluate_pose(window.session()->model(), pose).vertices;
  const Vertices& shown = window.view()->positions();
  if (shown.rows() != expected.rows() || shown.cols() != expected.cols())
    return "the view shows " + std::to_string(shown.rows()) + " vertices, the model decodes " + std::to_string(expected.rows());
  const double diagonal = (expected.colwise().maxCoeff() - expected.colwise().minCoeff()).norm();
  const double error = (shown - expected).cwiseAbs().maxCoeff();
  if (!(error <= 1e-5 * diagonal + 1e-7))
    return "the view is " + std::to_string(error) + " away from the decode of its pose (diagonal " + std::to_string(diagonal) + ")";
  const std::vector<float>& sliders = window.latentPanel()->latent();
  if (sliders.size() != pose.latent.size()) return "the sliders hold another latent size than the pose";
  for (size_t k = 0; k < sliders.size(); ++k)
    if (!(std::abs(sliders[k] - pose.latent[k]) <= 1e-5f * (1 + std::abs(pose.latent[k]))))
      return "slider " + std::to_string(k) + " shows " + std::to_string(sliders[k]) + ", the pose has " + std::to_string(pose.latent[k]);
  return {};
}

// What may change in the input folder: an autosave beside a session the run opened from there
// (Studio autosaves beside the session), and that session itself, which Edit ▸ Save session
// (Ctrl+S) writes back to where it was opened.
bool allowed_input_change(const std::string& change, const QString& session_path) {
  if (change.find(".demea-session.autosave") != std::string::npos) return true;
  return !session_path.isEmpty() && change == "changed " + session_path.toStdString();
}

// The machine may be shared: the user's real settings can change under another Studio. A change
// outside the sandbox is this run's when the file names the sandbox (Studio's settings hold recent
// files and autosave paths), or when it lies among the shipped models, which no one writes.
bool by_this_run(const std::string& change, const std::string& sandbox_root) {
  const std::string path = change.substr(change.find(' ') + 1);
  if (path.rfind(sandbox_root, 0) == 0 || path.find("/models") != std::string::npos) return true;
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string text(4 << 20, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  return text.find(sandbox_root) != std::string::npos;
}

std::string joined(const std::vector<std::string>& items, size_t limit = 5) {
  std::string out;
  for (size_t k = 0; k < items.size() && k < limit; ++k) out += (k ? "; " : "") + items[k];
  if (items.size() > limit) out += "; ... (" + std::to_string(items.size()) + " in all)";
  return out;
}

std::string answered_text(const DialogAnswerer& answerer) {
  std::string out;
  for (const auto& [kind, count] : answerer.answered()) out += (out.empty() ? "" : ", ") + std::to_string(count) + " " + kind;
  return out.empty() ? "none" : out;
}

// Appends "STATE <monotonic ms> <digest>" to the state log whenever the digest changes, so that a
// test that kills the run knows what it held at each moment.
class StateLog {
 public:
  StateLog(MainWindow& window, const QString& path) : window_(window) {
    if (!path.isEmpty()) file_ = std::fopen(path.toLocal8Bit().constData(), "a");
  }
  ~StateLog() {
    if (file_) std::fclose(file_);
  }
  void note() {
    if (!file_) return;
    const std::string digest = state_digest(window_);
    if (digest == last_) return;
    last_ = digest;
    std::fprintf(file_, "STATE %lld %s\n", monotonic_ms(), digest.c_str());
    std::fflush(file_);
  }
  void noteSoon() {
    if (!file_ || pending_) return;
    pending_ = true;
    QTimer::singleShot(0, &window_, [this] {
      pending_ = false;
      note();
    });
  }
  bool active() const { return file_ != nullptr; }

 private:
  MainWindow& window_;
  std::FILE* file_ = nullptr;
  std::string last_;
  bool pending_ = false;
};

}  // namespace

int run_monkey(const MonkeyOptions& options) {
  auto* application = dynamic_cast<StudioApplication*>(QCoreApplication::instance());
  const MonkeySandbox* sandbox = monkey_sandbox();
  if (!application || !sandbox) {
    std::cerr << "--monkey runs in demea-studio only, in a sandbox folder (--monkey-dir)\n";
    return 1;
  }
  QApplication::setAttribute(Qt::AA_DontUseNativeDialogs);
  QApplication::setQuitOnLastWindowClosed(false);  // File ▸ Quit closes the window; the run shows it again
  application->setCatchExceptions(true);
  install_monkey_crash_handler(options.seed);
  std::cout << "monkey: seed " << options.seed << ", " << options.actions << " actions, sandbox " << sandbox->root
            << "\nmonkey: full folder " << sandbox->full << " (" << sandbox->full_how << "), read-only folder "
            << sandbox->readonly << " (" << sandbox->readonly_how << ")" << std::endl;
  MonkeyFiles files;
  try {
    files = make_monkey_files(*sandbox);
  } catch (const std::exception& e) {  // no resources folder (the hand asset), an unwritable sandbox
    std::cerr << "monkey: cannot make its files: " << e.what() << std::endl;
    return 1;
  }
  if (!files.note.empty()) std::cout << "monkey: " << files.note << std::endl;

  // Folders no action may write to: the bad files, the shipped models, the user's real settings.
  FolderSnapshot protected_folders;
  protected_folders.add(sandbox->input);
  try {
    protected_folders.add(resource_dir() + "/models");
  } catch (const std::exception&) {
  }
  if (!sandbox->real_home.empty())
    for (const char* dir : {"/.config/DEMEA", "/.local/share/DEMEA", "/.cache/DEMEA"}) protected_folders.add(sandbox->real_home + dir);

  MainWindow window;
  window.resize(1100, 800);
  window.show();
  settle(300);
  DialogAnswerer answerer({[&files, sandbox] { return monkey_open_pool(files, *sandbox); }, files.folders,
                           {sandbox->good, sandbox->full, sandbox->readonly}},
                          &window);
  answerer.reseed(options.seed);
  const QString start = options.file.isEmpty() ? MainWindow::demoModelPath() : options.file;
  if (start.isEmpty() || !window.openFile(start)) std::cout << "monkey: could not open " << start.toStdString() << std::endl;
  wait_for_idle(window, 20000);

  StateLog state_log(window, options.state_log);
  if (state_log.active()) {
    const auto soon = [&state_log] { state_log.noteSoon(); };
    QObject::connect(window.editController(), &EditController::edited, &window, soon);
    QObject::connect(window.editController()->undoStack(), &QUndoStack::indexChanged, &window, soon);
    QObject::connect(window.editController()->undoStack(), &QUndoStack::cleanChanged, &window, soon);
    QObject::connect(window.sessionManager(), &SessionManager::keyframesChanged, &window, soon);
    QObject::connect(window.sessionManager(), &SessionManager::autosaved, &window, [&state_log] { state_log.note(); });
    state_log.note();
  }
  IdleMemoryRelease& release = application->idleMemoryRelease();
  release.setDelay(200);
  // A block of 60 s (or 60 times the limit, for sanitizer builds run with a larger one) is a freeze:
  // the run stops there.
  EventLoopWatchdog watchdog(options.hang_ms, std::max(60000, 60 * options.hang_ms));

  // An action that never returns while the event loop still runs (a nested loop nobody answers) is
  // reported with what the screen holds, and ends the run (the crash handler names the action).
  const long long stuck_ms = std::max(120000LL, 120LL * options.hang_ms);
  QElapsedTimer action_clock;
  action_clock.start();
  QTimer stuck;
  stuck.setInterval(1000);
  QObject::connect(&stuck, &QTimer::timeout, &window, [&action_clock, stuck_ms] {
    if (action_clock.elapsed() < stuck_ms) return;
    QWidget* modal = QApplication::activeModalWidget();
    QWidget* popup = QApplication::activePopupWidget();
    std::cerr << "\nSTUCK: the action has not returned for " << stuck_ms / 1000 << " s; modal: "
              << (modal ? modal->metaObject()->className() + (" \"" + modal->windowTitle().toStdString() + "\"") : "none")
              << ", popup: " << (popup ? popup->metaObject()->className() : "none") << std::endl;
    std::abort();
  });
  stuck.start();
  const std::vector<MonkeyAction> actions = monkey_actions();
  std::vector<int> weights;
  for (const MonkeyAction& action : actions) weights.push_back(action.weight);
  std::map<std::string, long long> counts;
  long long decode_checks = 0, decode_failures = 0, not_idle = 0, write_failures = 0, foreign_changes = 0;
  std::vector<std::string> findings;
  std::vector<double> memory_at, memory_kib, memory_heap_kib, memory_block_kib;
  std::vector<ResidentByKind> memory_kinds;
  std::vector<double> memory_heap_free_kib;
  const long long sample_every = std::max<long long>(5, options.actions / 40);
  QElapsedTimer clock;
  clock.start();
  for (long long i = 0; i < options.actions; ++i) {
    if (!window.isVisible()) {
      std::cout << "  the window was closed: shown again" << std::endl;
      window.show();
    }
    std::seed_seq seeds{options.seed, static_cast<unsigned>(i), static_cast<unsigned>(i >> 32)};
    std::mt19937 rng(seeds);
    const MonkeyAction& action = actions[std::discrete_distribution<size_t>(weights.begin(), weights.end())(rng)];
    answerer.reseed(static_cast<unsigned>(rng()));
    ++counts[action.name];
    set_monkey_action(i, action.name);
    std::cout << "monkey seed " << options.seed << " action " << i << ": " << action.name << std::endl;
    QElapsedTimer took;
    took.start();
    action_clock.restart();
    MonkeyContext context{window, rng, files, *sandbox, {}};
    action.run(context);
    std::cout << "  did: " << context.detail << " (" << took.elapsed() << " ms)" << std::endl;
    set_monkey_action(i, action.name + ": " + context.detail);
    action_clock.restart();

    // Most actions are waited for, so the checks see the result; the others overlap the next one.
    bool idle = false;
    if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.8) {
      idle = wait_for_idle(window, 15000);
      if (!idle) {
        std::cout << "  still busy after 15 s: cancelled the background work" << std::endl;
        cancel_background_work(window);
        idle = wait_for_idle(window, 15000);
      }
      if (!idle) ++not_idle;
    } else {
      settle(std::uniform_int_distribution<int>(0, 100)(rng));
    }
    watchdog.pause();
    if (idle) {
      ++decode_checks;
      std::string mismatch = decode_mismatch(window);
      for (int retry = 0; retry < 3 && !mismatch.empty(); ++retry) {  // a frame still on its way
        watchdog.resume();
        settle(300);
        wait_for_idle(window, 5000);
        watchdog.pause();
        mismatch = decode_mismatch(window);
      }
      if (!mismatch.empty()) {
        ++decode_failures;
        findings.push_back("action " + std::to_string(i) + " (" + action.name + ": " + context.detail + "): " + mismatch);
        std::cout << "  DECODE CHECK FAILED: " << mismatch << std::endl;
      }
    }
    std::vector<std::string> written;
    const std::vector<std::string> changes = protected_folders.retaken().changesSince(protected_folders);
    if (!changes.empty()) protected_folders = protected_folders.retaken();  // each change noted once
    for (const std::string& change : changes) {
      if (allowed_input_change(change, window.sessionManager()->sessionPath())) continue;
      if (!by_this_run(change, sandbox->root)) {
        std::cout << "  note: " << change << " by another program (it does not name this run's sandbox)" << std::endl;
        ++foreign_changes;
        continue;
      }
      written.push_back(change);
    }
    if (!written.empty()) {
      ++write_failures;
      findings.push_back("action " + std::to_string(i) + " (" + action.name + "): wrote outside the chosen folders: " + joined(written));
      std::cout << "  WROTE OUTSIDE THE CHOSEN FOLDERS: " << joined(written) << std::endl;
    }
    watchdog.resume();
    if (state_log.active()) state_log.note();
    if (options.pause_ms > 0) settle(options.pause_ms);
    if (idle && (i + 1) % sample_every == 0 && i + 1 > options.actions / 10) {  // the first tenth warms up
      // What grows on purpose is let go first, as the soak clears its undo history: the bundles
      // added to the comparison window and the undo history (a leak stays).
      if (ComparisonWindow* comparison = window.comparisonWindow(); comparison && comparison->bundleCount() > 0) {
        std::cout << "  memory sample: closed the comparison's " << comparison->bundleCount() << " bundles" << std::endl;
        comparison->clearBundles();
      }
      window.editController()->undoStack()->clear();
      wait_for_idle(window, 5000);
      const long long before = release.releases();
      if (wait_until([&] { return release.releases() > before; }, 3000)) {
        memory_at.push_back(static_cast<double>(i + 1));
        // The tensor block cache keeps up to 1 GiB of freed blocks for the next tensors of their size
        // on purpose: a random run's one large solve (629 handles) raised the resident set by
        // 150 MiB that the cache then held. The floor is judged without the cache's blocks.
        const double blocks = static_cast<double>(tensor_block_stats().mapped_bytes) / 1024.0;
        memory_kib.push_back(resident_kib() - blocks);
        memory_heap_kib.push_back(heap_in_use_kib());
        memory_block_kib.push_back(blocks);
        memory_kinds.push_back(resident_by_kind());
        memory_heap_free_kib.push_back(heap_free_kib());
      }
    }
  }
  std::cout << "monkey: the actions are done; cancelling what still runs" << std::endl;
  cancel_background_work(window);
  wait_for_idle(window, 30000);
  const double seconds = static_cast<double>(clock.elapsed()) / 1000;

  const std::vector<EventLoopWatchdog::Block> hangs = watchdog.hangs();
  const EventLoopWatchdog::Block longest = watchdog.longest();
  for (const EventLoopWatchdog::Block& hang : hangs)
    findings.push_back("event loop blocked " + std::to_string(static_cast<long long>(hang.ms)) + " ms in action " + hang.text);
  const long long exceptions = application->uncaughtExceptions();
  if (exceptions > 0) findings.push_back(std::to_string(exceptions) + " exceptions escaped event handlers (printed above)");
  const FloorRise floor = floor_rise(memory_at, memory_kib);
  const bool grows = floor_keeps_rising(memory_at, memory_kib, options.memory_limit_kib);
  if (grows) findings.push_back("the resident set's floor rose " + std::to_string(floor.rise) + " KiB");

  std::cout << "monkey: seed " << options.seed << ", " << options.actions << " actions in " << seconds << " s: 0 crashes, "
            << hangs.size() << " event-loop blocks over " << options.hang_ms << " ms (longest " << longest.ms << " ms, in action "
            << longest.text << "), " << exceptions << " uncaught exceptions, " << decode_checks << " decode checks ("
            << decode_failures << " failed; " << not_idle << " actions still busy after 30 s), " << write_failures
            << " actions that wrote outside the chosen folders (" << foreign_changes
            << " changes there by other programs); memory: resident without the tensor block cache " << (memory_kib.empty() ? 0 : memory_kib.front() / 1024)
            << " to " << (memory_kib.empty() ? 0 : memory_kib.back() / 1024) << " MiB, floor rose " << floor.rise << " KiB, "
            << floor.per_1000() << " KiB per 1000 actions (" << memory_at.size() << " samples, limit "
            << options.memory_limit_kib << ") " << (grows ? "TOO STEEP" : "ok") << "\nmonkey: dialogs answered: "
            << answered_text(answerer) << "\nmonkey: actions:";
  for (const auto& [name, count] : counts) std::cout << " " << name << " " << count << ";";
  std::cout << "\nmonkey: after action: resident without the tensor block cache MiB / heap in use MiB / cached tensor blocks MiB:";
  for (size_t k = 0; k < memory_at.size(); ++k)
    std::cout << " " << memory_at[k] << ":" << memory_kib[k] / 1024 << "/" << memory_heap_kib[k] / 1024 << "/"
              << memory_block_kib[k] / 1024;
  std::cout << "\nmonkey: after action: resident by mapping, MiB: [heap] / thread arenas / run-time code / other anonymous "
               "/ shared / /dev/dri / files / stacks; free in malloc's arenas:";
  for (size_t k = 0; k < memory_at.size(); ++k) {
    const ResidentByKind& m = memory_kinds[k];
    std::cout << " " << memory_at[k] << ":" << m.heap / 1024 << "/" << m.arenas / 1024 << "/" << m.executable / 1024 << "/"
              << m.anonymous / 1024 << "/" << m.shared / 1024 << "/" << m.device / 1024 << "/" << m.file / 1024 << "/"
              << m.stack / 1024 << ";" << memory_heap_free_kib[k] / 1024;
  }
  std::cout << "\n";
  for (const std::string& finding : findings) std::cout << "FINDING: " << finding << "\n";
  const bool passed = findings.empty();
  std::cout << (passed ? "monkey passed" : "monkey FAILED") << std::endl;
  return passed ? 0 : 1;
}

int run_monkey_restore() {
  const MonkeySandbox* sandbox = monkey_sandbox();
  if (!sandbox) {
    std::cerr << "--monkey-restore needs the sandbox of the killed run (--monkey-dir)\n";
    return 1;
  }
  QApplication::setAttribute(Qt::AA_DontUseNativeDialogs);
  MainWindow window;
  window.resize(1100, 800);
  window.show();
  settle(300);
  DialogAnswerer answerer({{}, {}, {}}, &window);
  answerer.setRestoreRecovery(true);
  const QStringList pending = SessionManager::pendingRecoveries();
  std::cout << "PENDING " << pending.size() << std::endl;
  const bool restored = window.offerRecovery();
  wait_for_idle(window, 30000);
  for (const std::string& message : answerer.takeMessages()) std::cout << "SHOWN " << message << std::endl;
  std::cout << "RESTORED " << (restored ? state_digest(window) : std::string("none")) << std::endl;
  for (const QString& left : SessionManager::pendingRecoveries()) SessionManager::discard(left);
  return 0;
}
#else
int run_monkey(const MonkeyOptions&) {
  std::cerr << "--monkey needs the engine's model library (this build opens meshes only)\n";
  return 1;
}
int run_monkey_restore() { return run_monkey({}); }
#endif

}  // namespace demea::studio
