// Comparison tables (paper Table 2) and histograms: layout, best cells, writers, bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "demea/core/error.hpp"
#include "demea/core/evaluation.hpp"

namespace {

demea::ErrorStats stats(double mean, double std) {
  demea::ErrorStats s;
  s.mean = mean;
  s.std = std;
  return s;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

demea::ErrorTable paper_hand_rows() {
  demea::ErrorTable table("mm");
  table.set("CA", "8", stats(8.12, 1.77));
  table.set("Ours", "8", stats(8.12, 1.73));
  table.set("CA", "32", stats(2.60, 0.60));
  table.set("Ours", "32", stats(2.51, 0.59));
  table.set("MCA", "8", stats(8.11, 1.77));
  return table;
}

TEST(ErrorTable, RowsAndColumnsKeepFirstUseOrderAndMissingCellsStayEmpty) {
  const demea::ErrorTable table = paper_hand_rows();
  EXPECT_EQ(table.rows(), (std::vector<std::string>{"CA", "Ours", "MCA"}));
  EXPECT_EQ(table.columns(), (std::vector<std::string>{"8", "32"}));
  EXPECT_FALSE(table.get("MCA", "32").has_value());
  EXPECT_DOUBLE_EQ(table.get("Ours", "32")->mean, 2.51);
  EXPECT_FALSE(table.get("FCA", "8").has_value());
  EXPECT_EQ(table.best_row(0), 2);  // MCA 8.11
  EXPECT_EQ(table.best_row(1), 1);  // Ours 2.51
}

TEST(ErrorTable, SettingACellTwiceKeepsTheLastValue) {
  demea::ErrorTable table;
  table.set("CA", "8", stats(1, 0));
  table.set("CA", "8", stats(2, 0));
  EXPECT_EQ(table.rows().size(), 1u);
  EXPECT_DOUBLE_EQ(table.get("CA", "8")->mean, 2);
}

TEST(ErrorTable, MarkdownHasMeanPlusMinusStdAndBoldBestPerColumn) {
  const std::string md = demea::error_table_markdown(paper_hand_rows());
  EXPECT_NE(md.find("| model | 8 | 32 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| CA | 8.12 ± 1.77 | 2.60 ± 0.60 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Ours | 8.12 ± 1.73 | **2.51 ± 0.59** |"), std::string::npos) << md;
  EXPECT_NE(md.find("| MCA | **8.11 ± 1.77** |  |"), std::string::npos) << md;
  EXPECT_NE(md.find("in mm"), std::string::npos);
}

TEST(ErrorTable, CsvHasMeanAndStdColumnsAndQuotesCommas) {
  demea::ErrorTable table = paper_hand_rows();
  table.set("demea, edl", "8", stats(0.5, 0.25));
  const std::string csv = demea::error_table_csv(table);
  std::istringstream lines(csv);
  std::string header, ca;
  std::getline(lines, header);
  std::getline(lines, ca);
  EXPECT_EQ(header, "model,8 mean,8 std,32 mean,32 std");
  EXPECT_EQ(ca, "CA,8.12,1.77,2.6,0.6");
  EXPECT_NE(csv.find("MCA,8.11,1.77,,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\"demea, edl\",0.5,0.25,,\n"), std::string::npos) << csv;
}

TEST(ErrorTable, WriterPicksFormatByExtensionAndRefusesOthers) {
  const auto dir = std::filesystem::temp_directory_path() / "demea_core_evaluation_test";
  std::filesystem::create_directories(dir);
  const demea::ErrorTable table = paper_hand_rows();
  demea::write_error_table((dir / "t.csv").string(), table);
  demea::write_error_table((dir / "t.MD").string(), table);
  EXPECT_EQ(read((dir / "t.csv").string()), demea::error_table_csv(table));
  EXPECT_EQ(read((dir / "t.MD").string()), demea::error_table_markdown(table));
  EXPECT_THROW(demea::write_error_table((dir / "t.txt").string(), table), demea::Error);
  EXPECT_THROW(demea::write_error_table((dir / "missing" / "t.csv").string(), table), demea::Error);
  std::filesystem::remove_all(dir);
}

TEST(ErrorTable, StatsFromEvaluationJson) {
  const auto s = demea::error_stats_from_json({{"mean", 1.5}, {"std", 0.5}, {"max", 4.0}, {"samples", 20}}, "eval");
  EXPECT_DOUBLE_EQ(s.mean, 1.5);
  EXPECT_DOUBLE_EQ(s.std, 0.5);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_EQ(s.count, 20);
  EXPECT_THROW(demea::error_stats_from_json({{"mean", 1.5}}, "eval"), demea::Error);
  EXPECT_THROW(demea::error_stats_from_json({{"mean", "x"}, {"std", 1}}, "eval"), demea::Error);
}

TEST(Histogram, CountsEveryValueOnceAndClampsOutliers) {
  Eigen::VectorXd values(7);
  values << -1.0, 0.0, 0.24, 0.25, 0.99, 1.0, 5.0;
  const auto counts = demea::histogram_counts(values, 0.0, 1.0, 4);
  EXPECT_EQ(counts, (std::vector<long long>{3, 1, 0, 3}));
  EXPECT_THROW(demea::histogram_counts(values, 0.0, 1.0, 0), demea::Error);
  EXPECT_THROW(demea::histogram_counts(values, 1.0, 1.0, 4), demea::Error);
}

}  // namespace
