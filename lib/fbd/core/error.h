#pragma once
// One exception type for the whole library. It carries what went wrong (a file,
// a clip, an option), optionally which field, and why, so every command can
// print "error: <what>: <why>" and pick an exit code without a stack trace.
#include <stdexcept>
#include <string>

namespace fbd {

enum class ErrorKind {
  kInput,     // bad input or usage: the user can fix it (exit code 2)
  kInternal,  // a failure of ours or of the system (exit code 1)
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string what, std::string reason, std::string field = {});

  ErrorKind kind() const { return kind_; }
  // The subject: usually a file path, a clip id or an option name.
  const std::string& subject() const { return subject_; }
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }
  int exit_code() const { return kind_ == ErrorKind::kInput ? 2 : 1; }

 private:
  ErrorKind kind_;
  std::string subject_;
  std::string reason_;
  std::string field_;
};

// Shorthands that read well at the throw site.
[[noreturn]] void throw_input_error(const std::string& what, const std::string& reason,
                                    const std::string& field = {});
[[noreturn]] void throw_internal_error(const std::string& what, const std::string& reason);

// Formats "what[ (field)]: reason".
std::string format_error(const std::string& what, const std::string& reason,
                         const std::string& field = {});

}  // namespace fbd
