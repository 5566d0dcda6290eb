#include "sumo/contacts.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace aida::sumo {
namespace {

// A striker slower than the struck vehicle by more than this did not run into it (both at rest: not a cut-in).
constexpr double kCutInSpeed_mps = 0.01;

template <typename Reduce>
double Over(const std::array<float, AccelerationHistory::kSteps>& values, int size, Reduce reduce, double init) {
  if (size == 0) return std::numeric_limits<double>::quiet_NaN();
  double acc = init;
  for (int i = 0; i < size; ++i) acc = reduce(acc, static_cast<double>(values[static_cast<std::size_t>(i)]));
  return acc;
}

double Min(double a, double b) { return std::min(a, b); }
double Sum(double a, double b) { return a + b; }

}  // namespace

void AccelerationHistory::Push(double commanded_mps2, double realised_mps2) {
  commanded_[static_cast<std::size_t>(next_)] = static_cast<float>(commanded_mps2);
  realised_[static_cast<std::size_t>(next_)] = static_cast<float>(realised_mps2);
  next_ = (next_ + 1) % kSteps;
  size_ = std::min(size_ + 1, kSteps);
}

double AccelerationHistory::min_commanded_mps2() const { return Over(commanded_, size_, Min, std::numeric_limits<double>::infinity()); }
double AccelerationHistory::mean_commanded_mps2() const { return Over(commanded_, size_, Sum, 0.0) / size_; }
double AccelerationHistory::min_realised_mps2() const { return Over(realised_, size_, Min, std::numeric_limits<double>::infinity()); }
double AccelerationHistory::mean_realised_mps2() const { return Over(realised_, size_, Sum, 0.0) / size_; }

int AccelerationHistory::overridden_steps() const {
  int n = 0;
  for (int i = 0; i < size_; ++i) n += std::abs(commanded_[static_cast<std::size_t>(i)] - realised_[static_cast<std::size_t>(i)]) > 1e-6f;
  return n;
}

const char* ContactClassName(ContactClass c) {
  switch (c) {
    case ContactClass::kPrimary:
      return "primary";
    case ContactClass::kSecondary:
      return "secondary";
    case ContactClass::kCutIn:
      return "cut-in";
    case ContactClass::kSumo:
      break;
  }
  return "sumo";
}

ContactClass ClassifyContact(const ContactParty& striker, const ContactParty& struck) {
  if (striker.speed_mps - struck.speed_mps < -kCutInSpeed_mps) return ContactClass::kCutIn;
  if (striker.controlled) {
    const bool came_in = striker.leader != struck.vehicle || striker.leader_entry_gap_m <= striker.min_gap_m;
    return came_in ? ContactClass::kCutIn : ContactClass::kPrimary;
  }
  if (struck.controlled && struck.history && struck.history->size() > 0 &&
      struck.history->min_realised_mps2() < -struck.decel_mps2 - 1e-6) {
    return ContactClass::kSecondary;
  }
  return ContactClass::kSumo;
}

std::string ContactCsvHeader() {
  return "time_s,class,type,striker,striker_model,struck,struck_model,striker_speed_mps,struck_speed_mps,closing_speed_mps,"
         "striker_commanded_min_mps2,striker_commanded_mean_mps2,striker_realised_min_mps2,striker_realised_mean_mps2,"
         "striker_overridden_steps,struck_realised_min_mps2,struck_decel_mps2,struck_leader_since_s,struck_entry_gap_m\n";
}

std::string ContactCsvRow(const Contact& c) {
  const AccelerationHistory* s = c.striker.history;
  const AccelerationHistory* v = c.struck.history;
  // Since when the struck vehicle has been the (model-driven) striker's leader, and the gap it came in at.
  const bool leads = c.striker.controlled && c.striker.leader == c.struck.vehicle;
  const auto number = [](const AccelerationHistory* h, double (AccelerationHistory::*f)() const) {
    return h && h->size() > 0 ? fmt::format("{:.4f}", (h->*f)()) : std::string();
  };
  return fmt::format("{:.1f},{},{},{},{},{},{},{:.4f},{:.4f},{:.4f},{},{},{},{},{},{},{:.3f},{},{}\n", c.time_s, ContactClassName(c.contact_class),
                     c.type, c.striker.vehicle, c.striker.model, c.struck.vehicle, c.struck.model, c.striker.speed_mps, c.struck.speed_mps,
                     c.closing_speed_mps(), number(s, &AccelerationHistory::min_commanded_mps2),
                     number(s, &AccelerationHistory::mean_commanded_mps2), number(s, &AccelerationHistory::min_realised_mps2),
                     number(s, &AccelerationHistory::mean_realised_mps2), s ? std::to_string(s->overridden_steps()) : std::string(),
                     number(v, &AccelerationHistory::min_realised_mps2), c.struck.decel_mps2, leads ? fmt::format("{:.1f}", c.striker.leader_since_s) : "",
                     leads ? fmt::format("{:.3f}", c.striker.leader_entry_gap_m) : "");
}

}  // namespace aida::sumo
