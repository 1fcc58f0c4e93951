#include <cstdlib>
#include <sstream>

#include "command.hpp"
#include "demea/core/error.hpp"

namespace demea::cli {

ArgParser::ArgParser(const Args& args, std::string usage)
    : args_(args), used_(args.size(), false), usage_(std::move(usage)) {}

namespace {
bool matches(const std::string& arg, const std::string& name, std::string* inline_value) {
  if (arg == name) return true;
  if (arg.rfind(name + "=", 0) == 0) {
    if (inline_value) *inline_value = arg.substr(name.size() + 1);
    return true;
  }
  return false;
}
}  // namespace

bool ArgParser::flag(const std::string& name) {
  bool seen = false;
  for (size_t i = 0; i < args_.size(); ++i)
    if (!used_[i] && args_[i] == name) used_[i] = seen = true;
  return seen;
}

bool ArgParser::has_option(const std::string& name) const {
  for (size_t i = 0; i < args_.size(); ++i)
    if (!used_[i] && matches(args_[i], name, nullptr)) return true;
  return false;
}

std::vector<std::string> ArgParser::options(const std::string& name) {
  std::vector<std::string> values;
  for (size_t i = 0; i < args_.size(); ++i) {
    std::string inline_value;
    if (used_[i] || !matches(args_[i], name, &inline_value)) continue;
    used_[i] = true;
    if (args_[i] != name) {
      values.push_back(inline_value);
    } else {
      if (i + 1 >= args_.size()) throw Error(name + " needs a value; usage: demea " + usage_);
      used_[i + 1] = true;
      values.push_back(args_[++i]);
    }
  }
  return values;
}

std::string ArgParser::option(const std::string& name, const std::string& fallback) {
  auto values = options(name);
  if (values.size() > 1) throw Error(name + " given more than once");
  return values.empty() ? fallback : values.front();
}

int ArgParser::int_option(const std::string& name, int fallback) {
  const std::string text = option(name);
  if (text.empty()) return fallback;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (*end != '\0' || end == text.c_str()) throw Error(name + " expects an integer, got '" + text + "'");
  return static_cast<int>(value);
}

double ArgParser::double_option(const std::string& name, double fallback) {
  const std::string text = option(name);
  if (text.empty()) return fallback;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (*end != '\0' || end == text.c_str()) throw Error(name + " expects a number, got '" + text + "'");
  return value;
}

std::vector<std::string> ArgParser::positionals() {
  std::vector<std::string> rest;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i]) continue;
    if (args_[i].size() > 2 && args_[i].rfind("--", 0) == 0)
      throw Error("unknown option " + args_[i] + "; usage: demea " + usage_);
    rest.push_back(args_[i]);
  }
  return rest;
}

HelpPage help_page(const Command& command) {
  return {"demea " + command.name, command.usage, command.summary, command.arguments, command.options, command.example};
}

std::string undeclared_option(const Command& command, const Args& args) {
  for (const auto& arg : args) {
    if (arg.size() <= 2 || arg.rfind("--", 0) != 0) continue;
    const std::string name = arg.substr(0, arg.find('='));
    bool declared = false;
    for (const auto& option : command.options) declared = declared || option.name == name;
    if (!declared) return name;
  }
  return {};
}

std::vector<float> parse_float_list(const std::string& option, const std::string& text) {
  std::vector<float> values;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    char* end = nullptr;
    const float v = std::strtof(item.c_str(), &end);
    if (item.empty() || *end != '\0') throw Error(option + ": '" + item + "' is not a number");
    values.push_back(v);
  }
  return values;
}

}  // namespace demea::cli
