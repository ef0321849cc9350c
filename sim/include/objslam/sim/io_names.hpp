#pragma once
// sim/ is written against the desktop formats library io/ (io/include/objslam/io):
// its names (Diagnostics, CsvTable, read_tum_trajectory, MapRow, ...) are
// used unqualified inside objslam::sim, as they were when they lived there.
namespace objslam::io {}
namespace objslam::sim {
using namespace objslam::io;
}  // namespace objslam::sim
