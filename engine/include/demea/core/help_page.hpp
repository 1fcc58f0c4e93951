#pragma once
// Help text of a program or subcommand, written once and shown two ways: as `--help` on the
// terminal and as a man page (roff), so the two never disagree. The CLI and Studio both use it.
#include <string>
#include <vector>

namespace demea {

// default_value of an option that must be given: shown as "(required)".
inline constexpr const char* kRequired = "required";

struct HelpOption {
  std::string name;           // "--count", or a positional argument's placeholder ("MESH")
  std::string value;          // placeholder of the value ("N"); empty for a flag or a positional
  std::string default_value;  // shown as "(default: ...)"; kRequired; empty when there is none
  std::string description;    // one sentence
};

struct HelpPage {
  std::string name;      // "demea data hand", "demea-studio"
  std::string usage;     // "data hand --count N --out DIR [--seed S]", without the program name
  std::string summary;   // one line
  std::vector<HelpOption> arguments;  // positional arguments
  std::vector<HelpOption> options;
  std::string example;   // one complete command line
};

// Terminal help: usage, summary, arguments, options with defaults, the example.
std::string help_text(const HelpPage& page);

// A man page (section 1) for `program`: NAME (`summary`, one line), SYNOPSIS, DESCRIPTION
// (`description`), then OPTIONS for a single page or COMMANDS with one subsection per page, and
// ENVIRONMENT (`environment`; may be empty).
std::string manual_page(const std::string& program, const std::string& version, const std::string& summary,
                        const std::string& description, const std::vector<HelpPage>& pages,
                        const std::vector<HelpOption>& environment);

}  // namespace demea
