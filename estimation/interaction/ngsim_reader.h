// Reader of NGSIM vehicle trajectory files (US-DOT Next Generation Simulation: US-101, I-80, Lankershim,
// Peachtree). Two forms are accepted, detected from the first line:
//   the original trajectory files: whitespace-separated, no header, 18 columns
//     Vehicle_ID Frame_ID Total_Frames Global_Time Local_X Local_Y Global_X Global_Y v_Length v_Width v_Class
//     v_Vel v_Acc Lane_ID Preceding Following Space_Headway Time_Headway
//   the open-data CSV (data.transportation.gov): a header naming these columns and more (O_Zone, D_Zone,
//     Int_ID, Section_ID, Direction, Movement, Location); columns are found by name, case-insensitively.
// Units as published: feet, feet/s, ms; frames of 0.1 s. Local_X is lateral (from the left edge of the
// section, in the direction of travel), Local_Y longitudinal, both of the vehicle's front centre.
//
// Validation (InputError naming file, line and field): every required column present; numbers parse
// completely and are finite; ids, frames, lanes and class integral; Vehicle_ID, Frame_ID >= 0; Lane_ID >= 1;
// length and width > 0. Rows may come in any order (the open data is not sorted).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace aida::interaction {

struct NgsimRow {
  int vehicle_id = 0, frame_id = 0;
  double local_x_ft = 0, local_y_ft = 0, length_ft = 0, width_ft = 0;
  int v_class = 2;     // 1 motorcycle, 2 automobile, 3 truck
  int lane_id = 1;     // 1 = leftmost
  int preceding = 0;   // Vehicle_ID of the preceding vehicle, 0 when none
  int location = 0;    // index into NgsimFile::locations
  long line = 0;       // 1-based source line
};

struct NgsimFile {
  std::string source;
  std::vector<std::string> locations;  // the CSV's Location values; {"ngsim"} for the original form
  std::vector<NgsimRow> rows;          // in file order
  bool csv = false;                    // open-data CSV (true) or original whitespace form
};

NgsimFile ParseNgsim(std::string_view text, const std::string& source);
NgsimFile ReadNgsim(const std::filesystem::path& path);

}  // namespace aida::interaction
