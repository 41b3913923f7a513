#include "fbd/vision/reference_span.h"

#include "fbd/core/error.h"

namespace fbd::vision {

std::vector<ReferenceSpan> reference_spans(const std::vector<double>& t_s,
                                           const std::vector<bool>& bidirectional) {
  if (t_s.size() != bidirectional.size())
    throw_input_error("reference_spans", "one flag per frame is needed");
  const double inf = std::numeric_limits<double>::infinity();
  const size_t n = t_s.size();
  std::vector<ReferenceSpan> out(n);
  double before = -inf;  // the latest frame that is not a B-frame
  for (size_t i = 0; i < n; ++i) {
    if (bidirectional[i])
      out[i].from_s = before;
    else
      before = t_s[i];
  }
  double after = inf;
  for (size_t i = n; i-- > 0;) {
    if (bidirectional[i])
      out[i].to_s = after;
    else
      after = t_s[i];
  }
  return out;
}

}  // namespace fbd::vision
