#include "fbd/core/error.h"

namespace fbd {

std::string format_error(const std::string& what, const std::string& reason,
                         const std::string& field) {
  std::string out = what;
  if (!field.empty()) out += " (" + field + ")";
  if (!reason.empty()) out += (out.empty() ? "" : ": ") + reason;
  return out;
}

Error::Error(ErrorKind kind, std::string what, std::string reason, std::string field)
    : std::runtime_error(format_error(what, reason, field)),
      kind_(kind),
      subject_(std::move(what)),
      reason_(std::move(reason)),
      field_(std::move(field)) {}

void throw_input_error(const std::string& what, const std::string& reason,
                       const std::string& field) {
  throw Error(ErrorKind::kInput, what, reason, field);
}

void throw_internal_error(const std::string& what, const std::string& reason) {
  throw Error(ErrorKind::kInternal, what, reason);
}

}  // namespace fbd
