// demea --help, every command's --help and the man page come from one table per command
// (Command in engine/cli/command.hpp); options that a command does not describe are refused.
#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <sstream>

#include "cli_run.hpp"

namespace {

using demea::testing::run_cli;

// Command names from the man page's subsections (.SS "demea NAME").
std::vector<std::string> command_names() {
  const auto man = run_cli("--man");
  EXPECT_EQ(man.exit_code, 0) << man.err;
  std::vector<std::string> names;
  std::istringstream lines(man.out);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind(".SS \"demea ", 0) == 0) names.push_back(line.substr(11, line.size() - 12));
  return names;
}

std::set<std::string> options_in(const std::string& text) {
  std::set<std::string> found;
  const std::regex option("--[a-z][a-z0-9-]*");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), option); it != std::sregex_iterator(); ++it)
    found.insert(it->str());
  return found;
}

TEST(CliHelp, EveryCommandDescribesEveryOptionOfItsUsageWithAnExample) {
  const auto names = command_names();
  ASSERT_GE(names.size(), 18u);
  for (const auto& name : names) {
    std::string unescaped = name;  // roff wrote "data\-hand"-style hyphens
    for (size_t at; (at = unescaped.find("\\-")) != std::string::npos;) unescaped.replace(at, 2, "-");
    const auto help = run_cli(unescaped + " --help");
    ASSERT_EQ(help.exit_code, 0) << unescaped << ": " << help.err;
    const std::string usage_line = help.out.substr(0, help.out.find('\n'));
    EXPECT_EQ(usage_line.rfind("usage: demea " + unescaped, 0), 0u) << help.out;
    const size_t example = help.out.find("\nexample:\n  ");
    ASSERT_NE(example, std::string::npos) << unescaped << " has no example:\n" << help.out;
    const std::string example_line = help.out.substr(example + 12, help.out.find('\n', example + 12) - example - 12);
    EXPECT_NE(example_line.find("demea " + unescaped), std::string::npos) << unescaped << ": " << example_line;
    const std::string described = help.out.substr(help.out.find('\n'));
    for (const auto& option : options_in(usage_line))
      EXPECT_NE(described.find("\n  " + option), std::string::npos) << unescaped << " does not describe " << option;
  }
}

TEST(CliHelp, UndescribedOptionsAreRefusedBeforeTheCommandRuns) {
  const auto run = run_cli("data hand --count 10 --out /nonexistent/x --colour red");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("unknown option --colour (see demea data hand --help)"), std::string::npos) << run.err;
}

TEST(CliHelp, TheManPageHasTheSectionsAndTheEnvironment) {
  const auto man = run_cli("--man");
  for (const char* part : {".TH DEMEA 1", ".SH NAME", ".SH SYNOPSIS", ".SH COMMANDS", ".SH ENVIRONMENT",
                           "DEMEA_RESOURCE_DIR", "(default: 10000)"})
    EXPECT_NE(man.out.find(part), std::string::npos) << part;
  const auto top = run_cli("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("demea COMMAND --help"), std::string::npos);
}

}  // namespace
