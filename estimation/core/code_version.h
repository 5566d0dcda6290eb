// The code version recorded in every output file (model files, dataset summaries, reports, DDS run
// descriptions) and in the resume signatures of `aida paper` and `aida sweep`: "0.1.0+<commit>", with
// "+dirty" when the build's tracked sources differ from that commit. Regenerated at every build
// (cmake/WriteCodeVersion.cmake), so a commit never leaves an older version in a newer binary.
#pragma once

namespace aida {

const char* CodeVersion();

}  // namespace aida
