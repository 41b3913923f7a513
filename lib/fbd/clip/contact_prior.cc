#include "fbd/clip/contact_prior.h"

#include <algorithm>

#include "fbd/core/enum_names.h"
#include "fbd/core/error.h"

namespace fbd::clip {
namespace {

constexpr EnumNames<PriorKind, 2> kPriorNames = {
    {{PriorKind::kKnownDistance, "known-distance"}, {PriorKind::kMaxDistance, "max-distance"}}};

void require_speed(double speed_mps) {
  if (!(speed_mps > 0)) throw_input_error("contact prior", "speed of sound must be > 0");
}

}  // namespace

std::string to_string(PriorKind kind) {
  return enum_name(kPriorNames, kind);
}

double ContactPrior::outside_s(double t_s) const {
  if (t_s < t_earliest_s) return t_earliest_s - t_s;
  if (t_s > t_latest_s) return t_s - t_latest_s;
  return 0;
}

ContactPrior prior_from_distance(double t_onset_s, double distance_m, double speed_mps,
                                 double gate_s) {
  require_speed(speed_mps);
  if (!(distance_m >= 0)) throw_input_error("contact prior", "distance must be >= 0", "distance_m");
  if (!(gate_s >= 0)) throw_input_error("contact prior", "gate must be >= 0", "event_max_offset_s");
  ContactPrior p;
  p.kind = PriorKind::kKnownDistance;
  p.t_onset_s = t_onset_s;
  p.t_earliest_s = p.t_latest_s = t_onset_s - distance_m / speed_mps;
  p.gate_s = gate_s;
  return p;
}

ContactPrior prior_from_max_distance(double t_onset_s, double max_distance_m, double speed_mps,
                                     double slack_s) {
  require_speed(speed_mps);
  if (!(max_distance_m > 0))
    throw_input_error("contact prior", "maximum distance must be > 0", "max_distance_m");
  if (!(slack_s >= 0)) throw_input_error("contact prior", "slack must be >= 0", "slack_s");
  ContactPrior p;
  p.kind = PriorKind::kMaxDistance;
  p.t_onset_s = t_onset_s;
  p.t_earliest_s = t_onset_s - max_distance_m / speed_mps;
  p.t_latest_s = t_onset_s;
  p.gate_s = slack_s;
  return p;
}

TimeSpan window_around(const ContactPrior& prior, double before_s, double after_s) {
  return {prior.t_earliest_s - before_s, prior.t_latest_s + after_s};
}

}  // namespace fbd::clip
