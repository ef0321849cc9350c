// `objslam import`: other systems' detection files -> detections.csv.
#include "objslam/sim/command.hpp"
#include "objslam/sim/importers.hpp"

static objslam::sim::CommandRegistrar reg("import", "convert yolo|oaslam|eao|ellipsoid detections to detections.csv",
                                          &objslam::sim::run_import_command);
