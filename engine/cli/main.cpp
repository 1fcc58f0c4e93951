// demea: the command line over libdemea.
#include <unistd.h>

#include <cstdlib>

#include <algorithm>
#include <iostream>

#include "command.hpp"
#include "demea/error.hpp"
#include "demea/process.hpp"

namespace demea::cli {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

namespace {

void print_help() {
  std::cout << "demea " << DEMEA_VERSION << ": deep mesh autoencoders with embedded deformation\n\n"
            << "usage: demea COMMAND [ARGS]\n\ncommands:\n";
  auto commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  for (const auto& c : commands) std::cout << "  " << c.usage << "\n      " << c.summary << "\n";
}

}  // namespace
}  // namespace demea::cli

int main(int argc, char** argv) {
  // libgomp (used by LibTorch and OpenBLAS) spins idle threads by default; on a busy 2-core machine
  // that made 2-thread training 10x slower than 1 thread (8 vs 86 samples/s). The policy is read
  // only when libgomp loads, so set it and restart once.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
    ::setenv("OMP_WAIT_POLICY", "passive", 1);
    ::execv("/proc/self/exe", argv);  // returns only on failure; then run with the default policy
  }
  demea::keep_large_allocations();

  using namespace demea::cli;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_help();
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::cout << "demea " << DEMEA_VERSION << "\n";
    return 0;
  }
  // Two-word commands ("data check") win over one-word ones.
  const Command* found = nullptr;
  size_t consumed = 0;
  for (const auto& c : registry()) {
    if (args.size() >= 2 && c.name == args[0] + " " + args[1]) {
      found = &c;
      consumed = 2;
      break;
    }
  }
  if (!found) {
    for (const auto& c : registry()) {
      if (c.name == args[0]) {
        found = &c;
        consumed = 1;
        break;
      }
    }
  }
  if (!found) {
    std::cerr << "demea: unknown command '" << args[0] << "' (see demea --help)\n";
    return 2;
  }
  Args rest(args.begin() + static_cast<long>(consumed), args.end());
  if (std::find(rest.begin(), rest.end(), "--help") != rest.end()) {
    std::cout << "usage: demea " << found->usage << "\n" << found->summary << "\n";
    return 0;
  }
  try {
    return found->run(rest);
  } catch (const demea::Error& e) {
    std::cerr << "demea " << found->name << ": " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "demea " << found->name << ": internal error: " << e.what() << "\n";
    return 3;
  }
}
