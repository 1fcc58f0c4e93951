// demea: the command line over libdemea.
#include <unistd.h>

#include <cstdlib>

#include <algorithm>
#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/core/process.hpp"

namespace demea::cli {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

namespace {

const char* kDescription =
    "demea trains mesh autoencoders with an embedded deformation layer (DEMEA, Tretschk et al., ECCV 2020) and "
    "their baselines, generates and checks datasets, evaluates and compares models, and decodes, interpolates, "
    "transfers and edits meshes through a model bundle (.demea). Each command prints its own help with --help.";

const std::vector<HelpOption> kEnvironment = {
    {"DEMEA_RESOURCE_DIR", "", "",
     "Folder with the shipped hand asset and demo models; by default share/demea beside the installed program"},
    {"OMP_WAIT_POLICY", "", "passive", "OpenMP idle policy; demea sets passive unless it is set"},
    {"WORLD_SIZE, RANK, MASTER_ADDR, MASTER_PORT", "", "",
     "demea train's --world-size, --rank and --master when those are not given (the names PyTorch's launchers set)"},
    {"GLOO_SOCKET_IFNAME", "", "", "Network interface for distributed training when the master is not on loopback"}};

std::vector<Command> sorted_commands() {
  auto commands = registry();
  std::sort(commands.begin(), commands.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  return commands;
}

void print_help() {
  std::cout << "demea " << DEMEA_VERSION << ": deep mesh autoencoders with embedded deformation\n\n"
            << "usage: demea COMMAND [ARGS]     demea COMMAND --help     demea --version     demea --man\n\ncommands:\n";
  for (const auto& c : sorted_commands()) std::cout << "  " << c.usage << "\n      " << c.summary << "\n";
  std::cout << "\nenvironment:\n";
  for (const auto& e : kEnvironment) std::cout << "  " << e.name << "\n      " << e.description << "\n";
}

void print_manual_page() {
  std::vector<HelpPage> pages;
  for (const auto& c : sorted_commands()) pages.push_back(help_page(c));
  std::cout << manual_page("demea", DEMEA_VERSION, "deep mesh autoencoders with embedded deformation: the command line",
                           kDescription, pages, kEnvironment);
}

}  // namespace
}  // namespace demea::cli

int main(int argc, char** argv) {
  // libgomp (used by LibTorch and OpenBLAS) spins idle threads by default; on a busy 2-core machine
  // that made 2-thread training 10x slower than 1 thread (8 vs 86 samples/s). The policy is read
  // only when libgomp loads, so set it and restart once.
  // --help, --man and --version only print, so they skip the restart (CliHelp runs every command's help).
  const bool prints_only = std::any_of(argv + 1, argv + argc, [](const char* arg) {
    const std::string a = arg;
    return a == "--help" || a == "-h" || a == "--man" || a == "--version";
  });
  if (std::getenv("OMP_WAIT_POLICY") == nullptr && !prints_only) {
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
  if (args[0] == "--man") {
    print_manual_page();
    return 0;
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
  if (std::find(rest.begin(), rest.end(), "--help") != rest.end() || std::find(rest.begin(), rest.end(), "-h") != rest.end()) {
    std::cout << help_text(help_page(*found));
    return 0;
  }
  if (const std::string unknown = undeclared_option(*found, rest); !unknown.empty()) {
    std::cerr << "demea " << found->name << ": unknown option " << unknown << " (see demea " << found->name << " --help)\n";
    return 1;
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
