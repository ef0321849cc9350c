// `objslam import`: other systems' detection files -> detections.csv.
#include "command.hpp"
#include "objslam/apps/commands.hpp"

static objslam::apps::CommandRegistrar reg("import", "convert yolo|oaslam|eao|ellipsoid detections to detections.csv",
                                          &objslam::apps::run_import_command);
