// The seed study as a demo for `fieldtune serve --demo FILE.csv`: the paper's Box-Behnken design and its 17 results.
// Not thread-safe: call at start-up, before serving.
#pragma once

#include <string>

#include "core/status.h"
#include "server/store/store.h"

namespace fieldtune {

// When the store has no studies, creates the seed study (omega 2.62..3.39 rad/s, theta 140..170 deg, lM 40..58 mm,
// success 0..100 %, Box-Behnken with 5 centre points) and stores the results of `csv_path` (columns omega, theta, lM,
// success), each matched to the planned run nearest in coded units. Does nothing when a study exists.
Status LoadDemoStudy(Store& store, const std::string& csv_path);

}  // namespace fieldtune
