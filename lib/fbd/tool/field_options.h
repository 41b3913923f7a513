#pragma once
// Command-line options generated from a config struct's field table, so a
// flag, its config-file key and the recorded settings share one name.
// Options given on the command line or in the --config file override a base
// config (a profile); the rest keep the base's values.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "fbd/core/config_text.h"
#include "fbd/tool/non_negative.h"

namespace fbd::tool {

template <typename Config>
class FieldOptions {
 public:
  // `visit(v)` calls v(name, &Config::member, help) for every field.
  template <typename Visit>
  FieldOptions(CLI::App& app, const Config& shown_defaults, Visit visit) : parsed_(shown_defaults) {
    visit([&](const char* name, auto member, const char* help) {
      using Field = std::decay_t<decltype(parsed_.*member)>;
      const std::string flag = "--" + ConfigText::flag_name(name);
      CLI::Option* opt = nullptr;
      // Booleans are flags: --name sets true, --name=false sets false.
      if constexpr (std::is_same_v<Field, bool>)
        opt = app.add_flag(flag, parsed_.*member,
                           std::string(help) + (parsed_.*member ? " (default: on; --" : " (default: off; --") +
                               ConfigText::flag_name(name) + "=false turns it off)");
      else
        opt = app.add_option(flag, parsed_.*member, help);
      if constexpr (std::is_integral_v<Field> && std::is_unsigned_v<Field> &&
                    !std::is_same_v<Field, bool>)
        opt->check(non_negative());
      if constexpr (std::is_same_v<Field, std::vector<std::string>> ||
                    std::is_same_v<Field, std::vector<double>> ||
                    std::is_same_v<Field, std::vector<int>>)
        opt->delimiter(',');
      copies_.push_back([this, opt, member](Config& dst) {
        if (opt->count() > 0) dst.*member = parsed_.*member;
      });
    });
  }
  FieldOptions(const FieldOptions&) = delete;
  FieldOptions& operator=(const FieldOptions&) = delete;

  // The values parsed so far, defaults included (e.g. to read the profile name).
  const Config& parsed() const { return parsed_; }
  // `base` with every option that was given (flag or config key) applied.
  Config apply(Config base) const {
    for (const auto& copy : copies_) copy(base);
    return base;
  }

 private:
  Config parsed_;
  std::vector<std::function<void(Config&)>> copies_;
};

}  // namespace fbd::tool
