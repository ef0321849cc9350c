// Ground-truth object conversion and text output of the evaluation (the
// run's map.csv and map_history.csv readers are in io/map_csv.hpp).
#include "objslam/eval/eval.hpp"

namespace objslam::eval {

GtObject to_gt_object(const ObjectRow& row) {
  GtObject g;
  g.instance = row.instance;
  g.label = row.label;
  g.c = row.c;
  g.d = row.d;
  g.R = row.q.normalized().toRotationMatrix();
  return g;
}

bool read_gt_objects(const std::string& path, std::vector<GtObject>& out, Diagnostics& diag) {
  std::vector<ObjectRow> rows;
  if (!sim::read_objects_csv(path, rows, diag)) return false;
  for (const auto& r : rows) out.push_back(to_gt_object(r));
  return true;
}

}  // namespace objslam::eval
