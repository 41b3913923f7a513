#pragma once
// The documented default configs in configs/ must list every option of
// their command: "# key = <default>" with the option's help above it.
#include <gtest/gtest.h>

#include <string>

#include "fbd/core/atomic_file.h"
#include "fbd/core/config_text.h"

namespace fbd::testing {

template <typename Config, typename Visit>
void expect_config_file_lists_every_key(const std::string& file, const Config& defaults,
                                        Visit visit, int min_keys) {
  const std::string text = read_text_file(std::string(FBD_SOURCE_DIR) + "/configs/" + file);
  int keys = 0;
  visit([&](const char* name, auto member, const char* help) {
    ++keys;
    ConfigText line;
    line.add(ConfigText::flag_name(name), defaults.*member);
    std::string expected = line.str();
    if (!expected.empty() && expected.back() == '\n') expected.pop_back();
    EXPECT_NE(text.find("# " + expected + "\n"), std::string::npos)
        << file << ": want '# " << expected << "'";
    EXPECT_NE(text.find(help), std::string::npos) << file << ": help of " << name;
  });
  EXPECT_GE(keys, min_keys) << file;
}

}  // namespace fbd::testing
