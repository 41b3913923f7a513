#pragma once
// CSV tables (RFC 4180 quoting) with errors that name the file, line and column.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fbd::io {

class CsvTable {
 public:
  // Parses `text`; `source` names it in errors (usually the file path).
  static CsvTable parse(const std::string& text, const std::string& source);
  static CsvTable read(const std::filesystem::path& path);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& header() const { return header_; }
  size_t rows() const { return rows_.size(); }
  bool has_column(const std::string& name) const { return index_.count(name) > 0; }
  // Cell text ("" when empty). Throws when the column is unknown.
  const std::string& cell(size_t row, const std::string& column) const;
  // 1-based line in the source where a row starts, for error messages.
  size_t line_of(size_t row) const { return lines_.at(row); }

  // Typed access with errors "<source>: line L, column C: <reason>".
  std::optional<double> number(size_t row, const std::string& column) const;
  [[noreturn]] void fail(size_t row, const std::string& column, const std::string& reason) const;

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::map<std::string, size_t> index_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<size_t> lines_;
};

// Writes a CSV through a temporary file. Fields with commas, quotes or newlines are quoted.
class CsvWriter {
 public:
  explicit CsvWriter(std::vector<std::string> header);
  void add_row(const std::vector<std::string>& cells);
  std::string str() const { return text_; }
  void save(const std::filesystem::path& path) const;
  static std::string quote(const std::string& field);

 private:
  size_t columns_;
  std::string text_;
};

}  // namespace fbd::io
