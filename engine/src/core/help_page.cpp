#include "demea/core/help_page.hpp"

#include <cctype>
#include <sstream>

namespace demea {

namespace {

std::string option_label(const HelpOption& option) {
  return option.value.empty() ? option.name : option.name + " " + option.value;
}

std::string with_default(const HelpOption& option) {
  if (option.default_value.empty()) return option.description;
  if (option.default_value == kRequired) return option.description + " (required)";
  return option.description + " (default: " + option.default_value + ")";
}

void append_items(std::ostringstream& out, const char* heading, const std::vector<HelpOption>& items) {
  if (items.empty()) return;
  out << "\n" << heading << ":\n";
  for (const auto& item : items) out << "  " << option_label(item) << "\n      " << with_default(item) << "\n";
}

// roff: backslashes doubled, hyphens of options literal, and a line that starts with '.' or '\''
// guarded so that it is not read as a request.
std::string roff(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\\') out += "\\e";
    else if (c == '-') out += "\\-";
    else out += c;
  }
  if (!out.empty() && (out[0] == '.' || out[0] == '\'')) out = "\\&" + out;
  return out;
}

void append_man_items(std::ostringstream& out, const std::vector<HelpOption>& items) {
  for (const auto& item : items) {
    out << ".TP\n\\fB" << roff(item.name) << "\\fR";
    if (!item.value.empty()) out << " \\fI" << roff(item.value) << "\\fR";
    out << "\n" << roff(with_default(item)) << "\n";
  }
}

}  // namespace

std::string help_text(const HelpPage& page) {
  std::ostringstream out;
  out << "usage: " << page.name.substr(0, page.name.find(' ')) << " " << page.usage << "\n" << page.summary << "\n";
  append_items(out, "arguments", page.arguments);
  append_items(out, "options", page.options);
  if (!page.example.empty()) out << "\nexample:\n  " << page.example << "\n";
  return out.str();
}

std::string manual_page(const std::string& program, const std::string& version, const std::string& summary,
                        const std::string& description, const std::vector<HelpPage>& pages,
                        const std::vector<HelpOption>& environment) {
  std::ostringstream out;
  std::string upper = program;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const bool subcommands = pages.size() > 1;
  out << ".TH " << roff(upper) << " 1 \"\" \"" << roff(program + " " + version) << "\" \"User Commands\"\n"
      << ".SH NAME\n" << roff(program) << " \\- " << roff(summary) << "\n"
      << ".SH SYNOPSIS\n";
  for (const auto& page : pages) out << ".B " << roff(program) << "\n" << roff(page.usage) << "\n.br\n";
  out << ".SH DESCRIPTION\n" << roff(description) << "\n" << (subcommands ? ".SH COMMANDS\n" : ".SH OPTIONS\n");
  for (const auto& page : pages) {
    if (subcommands) out << ".SS \"" << roff(page.name) << "\"\n" << roff(page.summary) << "\n";
    append_man_items(out, page.arguments);
    append_man_items(out, page.options);
    if (!page.example.empty()) out << ".PP\nExample:\n.RS\n.nf\n" << roff(page.example) << "\n.fi\n.RE\n";
  }
  if (!environment.empty()) {
    out << ".SH ENVIRONMENT\n";
    append_man_items(out, environment);
  }
  return out.str();
}

}  // namespace demea
