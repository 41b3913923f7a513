#pragma once
// Writes "key = value" TOML lines for a flat config, in the form the commands
// read back with --config (keys are the long flag names).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fbd {

class ConfigText {
 public:
  void comment(const std::string& text);
  void add(const std::string& key, const std::string& value);
  void add(const std::string& key, const std::filesystem::path& value) { add(key, value.string()); }
  void add(const std::string& key, const char* value) { add(key, std::string(value)); }
  void add(const std::string& key, bool value);
  void add(const std::string& key, int value) { add_raw(key, std::to_string(value)); }
  void add(const std::string& key, uint64_t value) { add_raw(key, std::to_string(value)); }
  void add(const std::string& key, double value);
  void add(const std::string& key, const std::vector<std::string>& values);
  void add(const std::string& key, const std::vector<double>& values);
  void add(const std::string& key, const std::vector<int>& values);
  const std::string& str() const { return text_; }

  static std::string flag_name(const std::string& field);  // distance_min_m → distance-min-m

 private:
  void add_raw(const std::string& key, const std::string& value);
  std::string text_;
};

}  // namespace fbd
