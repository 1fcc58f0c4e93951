#include "demea/core/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "demea/io/atomic_file.hpp"
#include "demea/core/error.hpp"

namespace demea {

namespace {

int index_of(std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it != names.end()) return static_cast<int>(it - names.begin());
  names.push_back(name);
  return static_cast<int>(names.size()) - 1;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string significant(double value, int digits) {
  std::ostringstream out;
  out << std::setprecision(digits) << value;
  return out.str();
}

std::string fixed(double value, int decimals) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(decimals) << value;
  return out.str();
}

std::string markdown_cell(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

void ErrorTable::set(const std::string& row, const std::string& column, const ErrorStats& stats) {
  const int r = index_of(rows_, row);
  const int c = index_of(columns_, column);
  cells_.resize(rows_.size());
  for (auto& cells : cells_) cells.resize(columns_.size());
  cells_[static_cast<size_t>(r)][static_cast<size_t>(c)] = stats;
}

std::optional<ErrorStats> ErrorTable::get(const std::string& row, const std::string& column) const {
  const auto r = std::find(rows_.begin(), rows_.end(), row);
  const auto c = std::find(columns_.begin(), columns_.end(), column);
  if (r == rows_.end() || c == columns_.end()) return std::nullopt;
  return cells_[static_cast<size_t>(r - rows_.begin())][static_cast<size_t>(c - columns_.begin())];
}

int ErrorTable::best_row(int column) const {
  int best = -1;
  for (size_t r = 0; r < rows_.size(); ++r) {
    const auto& cell = cells_[r][static_cast<size_t>(column)];
    if (cell && (best < 0 || cell->mean < cells_[static_cast<size_t>(best)][static_cast<size_t>(column)]->mean))
      best = static_cast<int>(r);
  }
  return best;
}

ErrorStats error_stats_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object() || !j.contains("mean") || !j.contains("std") || !j["mean"].is_number() || !j["std"].is_number())
    throw Error(source, "evaluation result has no numeric \"mean\" and \"std\"");
  ErrorStats stats;
  stats.mean = j["mean"].get<double>();
  stats.std = j["std"].get<double>();
  auto number = [&](const char* key) { return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0; };
  stats.median = number("median");
  stats.max = number("max");
  stats.rms = number("rms");
  stats.count = static_cast<long long>(number("samples"));
  return stats;
}

std::string error_table_csv(const ErrorTable& table, int digits) {
  std::ostringstream out;
  out << "model";
  for (const std::string& column : table.columns())
    out << "," << csv_field(column + " mean") << "," << csv_field(column + " std");
  out << "\n";
  for (const std::string& row : table.rows()) {
    out << csv_field(row);
    for (const std::string& column : table.columns()) {
      const auto cell = table.get(row, column);
      out << "," << (cell ? significant(cell->mean, digits) : "") << "," << (cell ? significant(cell->std, digits) : "");
    }
    out << "\n";
  }
  return out.str();
}

std::string error_table_markdown(const ErrorTable& table, int decimals) {
  std::ostringstream out;
  out << "| model |";
  for (const std::string& column : table.columns()) out << " " << markdown_cell(column) << " |";
  out << "\n|---|";
  for (size_t c = 0; c < table.columns().size(); ++c) out << "---|";
  out << "\n";
  std::vector<int> best(table.columns().size());
  for (size_t c = 0; c < best.size(); ++c) best[c] = table.best_row(static_cast<int>(c));
  for (size_t r = 0; r < table.rows().size(); ++r) {
    out << "| " << markdown_cell(table.rows()[r]) << " |";
    for (size_t c = 0; c < table.columns().size(); ++c) {
      const auto cell = table.get(table.rows()[r], table.columns()[c]);
      std::string text = cell ? fixed(cell->mean, decimals) + " ± " + fixed(cell->std, decimals) : "";
      if (cell && best[c] == static_cast<int>(r) && table.rows().size() > 1) text = "**" + text + "**";
      out << " " << text << " |";
    }
    out << "\n";
  }
  out << "\nAverage per-vertex error on the test split (mean ± std, in " << table.units() << ").\n";
  return out.str();
}

void write_error_table(const std::string& path, const ErrorTable& table) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  std::string text;
  if (extension == ".csv") text = error_table_csv(table);
  else if (extension == ".md" || extension == ".markdown") text = error_table_markdown(table);
  else throw Error(path, "unknown table format (use .csv or .md)");
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

std::vector<long long> histogram_counts(const Eigen::VectorXd& values, double low, double high, int bins) {
  if (bins < 1) throw Error("histogram: needs at least one bin, got " + std::to_string(bins));
  if (!(high > low)) throw Error("histogram: empty range [" + std::to_string(low) + ", " + std::to_string(high) + "]");
  std::vector<long long> counts(static_cast<size_t>(bins), 0);
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    const double t = (values(i) - low) / (high - low);
    const int bin = std::isfinite(t) ? static_cast<int>(std::clamp(t * bins, 0.0, bins - 1.0)) : bins - 1;
    ++counts[static_cast<size_t>(bin)];
  }
  return counts;
}

}  // namespace demea
