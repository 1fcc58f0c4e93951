#pragma once
// The user actions of a --monkey run, each a name, a weight (how often it is drawn) and what it
// does to the real main window with the action's own random generator. Each describes what it
// did in `detail`, which the run logs.
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "monkey/monkey_files.hpp"
#include "monkey/monkey_sandbox.hpp"

namespace demea::studio {

class MainWindow;

struct MonkeyContext {
  MainWindow& window;
  std::mt19937& rng;
  const MonkeyFiles& files;
  const MonkeySandbox& sandbox;
  std::string detail;
};

struct MonkeyAction {
  std::string name;
  int weight = 1;
  std::function<void(MonkeyContext&)> run;
};

std::vector<MonkeyAction> monkey_actions();

// Every file a user could pick to open now: shipped bundles, the bad files, meshes, images and
// the sessions the run saved into the sandbox.
std::vector<std::string> monkey_open_pool(const MonkeyFiles& files, const MonkeySandbox& sandbox);

// Cancels whatever runs in the background (solves, exports, encodings, the latent map, builds).
void cancel_background_work(MainWindow& window);

}  // namespace demea::studio
