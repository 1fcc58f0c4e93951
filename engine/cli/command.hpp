#pragma once
// Subcommands register themselves; main() dispatches on the first argument. Each command lives in
// its own cmd_*.cpp so that adding one touches no other file.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "demea/core/help_page.hpp"

namespace demea::cli {

using Args = std::vector<std::string>;  // arguments after the command name

struct Command {
  std::string name;     // may contain a space for two-word commands ("data check")
  std::string usage;    // one line: "template MESH [--graph-nodes N] ..."
  std::string summary;  // one line
  std::function<int(const Args&)> run;
  std::vector<HelpOption> arguments;  // positional arguments, for --help and the man page
  // Every option run() reads, with its default; main() rejects any other "--name" before run().
  std::vector<HelpOption> options;
  std::string example;  // one complete command line
};

std::vector<Command>& registry();

// The command's help as `demea NAME --help` and the man page show it.
HelpPage help_page(const Command& command);

// The first "--name" (or "--name=value") in `args` that `command` does not declare; empty if none.
std::string undeclared_option(const Command& command, const Args& args);

struct Registrar {
  explicit Registrar(Command command) { registry().push_back(std::move(command)); }
};

// Small argument helpers. Each throws demea::Error with a usage message on bad input.
class ArgParser {
 public:
  ArgParser(const Args& args, std::string usage);
  // Options: "--name value" or "--name=value"; flags: "--name".
  bool flag(const std::string& name);
  std::string option(const std::string& name, const std::string& fallback = {});
  std::vector<std::string> options(const std::string& name);  // repeatable option
  bool has_option(const std::string& name) const;
  int int_option(const std::string& name, int fallback);
  double double_option(const std::string& name, double fallback);
  // What remains after options and flags were taken; throws on unknown "--x" left over.
  std::vector<std::string> positionals();
  const std::string& usage() const { return usage_; }

 private:
  Args args_;
  std::vector<bool> used_;
  std::string usage_;
};

// "v1,v2,..." -> numbers; throws demea::Error naming `option` and the item that is not a number.
std::vector<float> parse_float_list(const std::string& option, const std::string& text);

// The pose options that `data pose` and `character` share (PoseDatasetOptions).
inline const HelpOption kPoseSpaceOption{
    "--pose-space", "clips|random|limits|correlated|symmetric", "clips with at least 300 clip frames, else correlated",
    "Which poses: the clips' frames only; independent +-30 degree boxes per joint; the joints' own limits; a few "
    "factors driving whole limb chains; left and right joints mirrored"};
inline const HelpOption kClipsOption{
    "--clips", "FILE", "", "Animation clips of another file with the same skeleton (joints matched by name); repeatable"};
inline const HelpOption kNoClipsOption{"--no-clips", "", "", "Drawn poses only, ignore the asset's animation clips"};
inline const HelpOption kMaxStretchOption{
    "--max-stretch", "S", "0.25",
    "Drawn poses whose skin stretches more than S (99th percentile of the edges' relative length change) are eased "
    "toward the rest pose until it does not; 0: as drawn"};

}  // namespace demea::cli
