#include "fbd/core/config_text.h"

#include <cmath>
#include <sstream>

namespace fbd {
namespace {
std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
std::string number(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  std::string out = s.str();
  if (std::isfinite(v) && out.find_first_of(".e") == std::string::npos) out += ".0";
  return out;
}
}  // namespace

std::string ConfigText::flag_name(const std::string& field) {
  std::string out = field;
  for (char& c : out)
    if (c == '_') c = '-';
  return out;
}

void ConfigText::comment(const std::string& text) { text_ += "# " + text + "\n"; }
void ConfigText::add_raw(const std::string& key, const std::string& value) {
  text_ += flag_name(key) + " = " + value + "\n";
}
void ConfigText::add(const std::string& key, const std::string& value) { add_raw(key, quote(value)); }
void ConfigText::add(const std::string& key, bool value) { add_raw(key, value ? "true" : "false"); }
void ConfigText::add(const std::string& key, double value) { add_raw(key, number(value)); }
void ConfigText::add(const std::string& key, const std::vector<std::string>& values) {
  std::string v = "[";
  for (size_t i = 0; i < values.size(); ++i) v += (i ? ", " : "") + quote(values[i]);
  add_raw(key, v + "]");
}
void ConfigText::add(const std::string& key, const std::vector<double>& values) {
  std::string v = "[";
  for (size_t i = 0; i < values.size(); ++i) v += (i ? ", " : "") + number(values[i]);
  add_raw(key, v + "]");
}

void ConfigText::add(const std::string& key, const std::vector<int>& values) {
  std::string v = "[";
  for (size_t i = 0; i < values.size(); ++i) v += (i ? ", " : "") + std::to_string(values[i]);
  add_raw(key, v + "]");
}

}  // namespace fbd
