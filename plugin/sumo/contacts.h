// Contacts in mixed traffic, explained (no libsumo; the controller fills the parties from SUMO).
//
// A contact's striker is SUMO's collider (the vehicle behind in a rear-end contact), the struck vehicle its
// victim. Its class:
//   cut-in    - a lane change or a merge put them into contact, not the striker's car following: the struck
//               vehicle was faster than the striker at contact (closing speed < -0.01 m/s: it moved into the
//               striker's path), or the striker is model-driven and the struck vehicle was not its leader
//               in the step before (it came in during the step of the contact), or became its leader
//               (either of them changed lanes or merged) already at or inside the striker's minGap, the
//               standstill gap SUMO's own drivers never accept, and stayed its leader until the contact.
//               Measured on the merging scenario: SUMO's continuous lane changes (lanechange.duration 3 s)
//               of model-driven cars move them beside or onto a car of the target lane, whose bumper gap is
//               then reported as 0 (and negative once the change ends); with speed mode 0 the cooperative
//               slowing SUMO's lane-change model asks of the cars involved is not applied, and a
//               car-following model sees no car in the next lane;
//   primary   - otherwise, the striker is model-driven: its own commands brought it into contact;
//   secondary - the striker is a SUMO driver and the struck vehicle is model-driven and braked, within the
//               last 3 s, harder than its vType's decel, which is all SUMO's followers assume a leader does
//               (SUMO's drivers are collision-free against leaders that keep to it);
//   sumo      - any other contact (SUMO's drivers among themselves, or against a model car that kept to its
//               decel).
#pragma once

#include <array>
#include <string>

namespace aida::sumo {

// The last kSteps (3 s at 0.1 s) commanded and realised accelerations of a controlled vehicle. Fixed size,
// no allocation.
class AccelerationHistory {
 public:
  static constexpr int kSteps = 30;
  void Push(double commanded_mps2, double realised_mps2);
  int size() const { return size_; }
  double min_commanded_mps2() const;  // NaN when empty
  double mean_commanded_mps2() const;
  double min_realised_mps2() const;
  double mean_realised_mps2() const;
  // Steps in which SUMO realised something else than the command (> 1e-6 m/s^2 apart).
  int overridden_steps() const;

 private:
  std::array<float, kSteps> commanded_{}, realised_{};
  int next_ = 0, size_ = 0;
};

enum class ContactClass { kPrimary, kSecondary, kCutIn, kSumo };
const char* ContactClassName(ContactClass c);

struct ContactParty {
  std::string vehicle;
  std::string model;  // model file stem, or "sumo:<vType>" for SUMO's drivers
  bool controlled = false;
  double speed_mps = 0;
  double decel_mps2 = 0;                             // the vType's decel
  // Controlled vehicles only: the vehicle's live history, valid during the contact callback only.
  const AccelerationHistory* history = nullptr;
  // Controlled vehicles: the current leader, when it became the leader and the bumper gap it had then.
  std::string leader;
  double leader_since_s = 0, leader_entry_gap_m = 0;
  double min_gap_m = 0;  // the vType's minGap
};

struct Contact {
  double time_s = 0;
  std::string type;  // SUMO's collision type
  ContactParty striker, struck;
  ContactClass contact_class = ContactClass::kSumo;
  double closing_speed_mps() const { return striker.speed_mps - struck.speed_mps; }
};

ContactClass ClassifyContact(const ContactParty& striker, const ContactParty& struck);

// contacts.csv: one row per contact onset.
std::string ContactCsvHeader();
std::string ContactCsvRow(const Contact& c);

}  // namespace aida::sumo
