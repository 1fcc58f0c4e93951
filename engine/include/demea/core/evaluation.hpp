#pragma once
// Comparison tables of test-split errors (paper Table 2 and its supplement version with standard
// deviations): rows are models, columns are latent sizes or bundles, cells "mean ± std" in the
// dataset's units. The numbers themselves come from demea::evaluate_model (training.hpp).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "demea/geometry/metrics.hpp"

namespace demea {

class ErrorTable {
 public:
  explicit ErrorTable(std::string units = "m") : units_(std::move(units)) {}

  // Sets the cell (row, column), adding the row/column in first-use order. A cell set twice
  // keeps the last value.
  void set(const std::string& row, const std::string& column, const ErrorStats& stats);
  std::optional<ErrorStats> get(const std::string& row, const std::string& column) const;

  const std::vector<std::string>& rows() const { return rows_; }
  const std::vector<std::string>& columns() const { return columns_; }
  const std::string& units() const { return units_; }

  // Index of the row with the lowest mean in `column` (bold in the paper); -1 when it is empty.
  int best_row(int column) const;

 private:
  std::string units_;
  std::vector<std::string> rows_, columns_;
  std::vector<std::vector<std::optional<ErrorStats>>> cells_;  // [row][column]
};

// ErrorStats from evaluate_model's JSON ({"mean","std","median","max","rms","samples"}); throws
// demea::Error(source, ...) when "mean" or "std" is missing.
ErrorStats error_stats_from_json(const nlohmann::json& j, const std::string& source);

// CSV: header "model,<column> mean,<column> std,...", one line per row, empty fields for missing
// cells, numbers with `digits` significant digits. Fields with commas or quotes are quoted.
std::string error_table_csv(const ErrorTable& table, int digits = 6);
// Markdown: "| model | <column> | ..." with cells "mean ± std" (fixed `decimals`), the best cell
// per column in bold, and a caption line naming the units.
std::string error_table_markdown(const ErrorTable& table, int decimals = 2);
// Writes the table atomically as CSV (".csv") or Markdown (".md", ".markdown"); throws
// demea::Error(path, ...) for any other extension or a write failure.
void write_error_table(const std::string& path, const ErrorTable& table);

// Counts of `values` in `bins` equal bins over [low, high]; values outside are clamped into the
// first/last bin. Throws demea::Error unless bins >= 1 and high > low.
std::vector<long long> histogram_counts(const Eigen::VectorXd& values, double low, double high, int bins);

}  // namespace demea
