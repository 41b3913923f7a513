#include "fbd/io/csv.h"

#include <cmath>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"

namespace fbd::io {

CsvTable CsvTable::parse(const std::string& text, const std::string& source) {
  CsvTable t;
  t.source_ = source;
  std::vector<std::vector<std::string>> records;
  std::vector<size_t> starts;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, field_started = false;
  size_t line = 1, record_line = 1;
  size_t i = 0;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) i = 3;  // spreadsheet BOM
  auto end_record = [&] {
    record.push_back(field);
    field.clear();
    field_started = false;
    const bool blank = record.size() == 1 && record[0].empty();
    if (!blank) {
      records.push_back(record);
      starts.push_back(record_line);
    }
    record.clear();
  };
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        field += c;
      }
    } else if (c == '"' && !field_started) {
      quoted = field_started = true;
    } else if (c == ',') {
      record.push_back(field);
      field.clear();
      field_started = false;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      end_record();
      ++line;
      record_line = line;
    } else {
      field += c;
      field_started = true;
    }
  }
  if (quoted) throw_input_error(source, "line " + std::to_string(record_line) + ": unterminated quoted field");
  if (field_started || !record.empty()) end_record();
  if (records.empty()) throw_input_error(source, "empty CSV: no header line");

  t.header_ = records.front();
  for (size_t c = 0; c < t.header_.size(); ++c) {
    std::string& h = t.header_[c];
    while (!h.empty() && std::isspace(static_cast<unsigned char>(h.back()))) h.pop_back();
    while (!h.empty() && std::isspace(static_cast<unsigned char>(h.front()))) h.erase(h.begin());
    if (h.empty()) throw_input_error(source, "line " + std::to_string(starts[0]) + ", column " +
                                                 std::to_string(c + 1) + ": empty column name");
    if (!t.index_.emplace(h, c).second)
      throw_input_error(source, "line " + std::to_string(starts[0]) + ": duplicate column '" + h + "'");
  }
  for (size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != t.header_.size())
      throw_input_error(source, "line " + std::to_string(starts[r]) + ": " +
                                    std::to_string(records[r].size()) + " fields, header has " +
                                    std::to_string(t.header_.size()));
    t.rows_.push_back(std::move(records[r]));
    t.lines_.push_back(starts[r]);
  }
  return t;
}

CsvTable CsvTable::read(const std::filesystem::path& path) {
  return parse(read_text_file(path), path.string());
}

const std::string& CsvTable::cell(size_t row, const std::string& column) const {
  auto it = index_.find(column);
  if (it == index_.end()) throw_input_error(source_, "no column '" + column + "'");
  return rows_.at(row).at(it->second);
}

void CsvTable::fail(size_t row, const std::string& column, const std::string& reason) const {
  throw_input_error(source_, "line " + std::to_string(line_of(row)) + ", column '" + column + "': " + reason);
}

std::optional<double> CsvTable::number(size_t row, const std::string& column) const {
  const std::string& s = cell(row, column);
  if (s.find_first_not_of(" \t") == std::string::npos) return std::nullopt;
  try {
    size_t used = 0;
    const double v = std::stod(s, &used);
    if (s.find_first_not_of(" \t", used) != std::string::npos) fail(row, column, "'" + s + "' is not a number");
    if (!std::isfinite(v)) fail(row, column, "'" + s + "' is not a finite number");
    return v;
  } catch (const std::logic_error&) {
    fail(row, column, "'" + s + "' is not a number");
  }
}

CsvWriter::CsvWriter(std::vector<std::string> header) : columns_(header.size()) { add_row(header); }

std::string CsvWriter::quote(const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) return field;
  std::string out = "\"";
  for (char c : field) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void CsvWriter::add_row(const std::vector<std::string>& cells) {
  if (cells.size() != columns_) throw_internal_error("CsvWriter", "row has wrong number of fields");
  for (size_t i = 0; i < cells.size(); ++i) text_ += (i ? "," : "") + quote(cells[i]);
  text_ += "\n";
}

void CsvWriter::save(const std::filesystem::path& path) const { write_text_file_atomic(path, text_); }

}  // namespace fbd::io
