// `objslam import ...` (see importers.hpp, run_import_command).
#include <cstdio>
#include <cstring>
#include <set>

#include "objslam/io/csv.hpp"
#include "objslam/sim/camera.hpp"
#include "objslam/sim/importers.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {
namespace {
void import_usage(std::FILE* f) {
  std::fprintf(f,
               "usage: objslam import yolo|oaslam|eao|ellipsoid INPUT [options]\n"
               "  INPUT: a folder of per-frame .txt files (yolo, eao, ellipsoid) or the JSON file (oaslam)\n"
               "  -o FILE              output detections.csv (default: detections.csv)\n"
               "  --names FILE         class names, one per line (default: the 80 COCO names)\n"
               "  --image-size WxH     image size (yolo needs it; others clip boxes to it)\n"
               "  --camera C           fr1|fr2|fr3|camera.csv: the image size from a camera\n"
               "  --rgb-list FILE      rgb.txt mapping file stems to timestamps\n"
               "  --min-score S        drop detections scoring below S\n"
               "  --strict             warnings are fatal (nothing written)\n"
               "see docs/FORMATS.md\n");
}
}  // namespace

int run_import_command(int argc, char** argv) {
  std::string kind, input, output = "detections.csv", names, size, camera, rgb_list;
  double min_score = 0;
  bool strict = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& dst) {
      if (i + 1 >= argc) return false;
      dst = argv[++i];
      return true;
    };
    std::string tmp;
    if (a == "-h" || a == "--help") {
      import_usage(stdout);
      return 0;
    } else if (a == "-o" || a == "--output") {
      if (!value(output)) return import_usage(stderr), 2;
    } else if (a == "--names") {
      if (!value(names)) return import_usage(stderr), 2;
    } else if (a == "--image-size") {
      if (!value(size)) return import_usage(stderr), 2;
    } else if (a == "--camera") {
      if (!value(camera)) return import_usage(stderr), 2;
    } else if (a == "--rgb-list") {
      if (!value(rgb_list)) return import_usage(stderr), 2;
    } else if (a == "--min-score") {
      if (!value(tmp) || !parse_double(tmp, min_score)) {
        std::fprintf(stderr, "import: --min-score needs a number\n");
        return 2;
      }
    } else if (a == "--strict") {
      strict = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "import: unknown option %s\n", a.c_str());
      import_usage(stderr);
      return 2;
    } else if (kind.empty()) {
      kind = a;
    } else if (input.empty()) {
      input = a;
    } else {
      std::fprintf(stderr, "import: unexpected argument %s\n", a.c_str());
      return 2;
    }
  }
  if (kind.empty() || input.empty()) {
    import_usage(stderr);
    return 2;
  }
  if (kind != "yolo" && kind != "oaslam" && kind != "eao" && kind != "ellipsoid") {
    std::fprintf(stderr, "import: unknown kind '%s' (yolo|oaslam|eao|ellipsoid)\n", kind.c_str());
    return 2;
  }
  Diagnostics diag;
  ImportOptions opt;
  opt.min_score = min_score;
  if (!names.empty() && !read_class_names(names, opt.class_names, diag)) {
    diag.print();
    return 1;
  }
  if (!size.empty()) {
    const std::size_t x = size.find('x');
    if (x == std::string::npos || !parse_int(size.substr(0, x), opt.image_width) ||
        !parse_int(size.substr(x + 1), opt.image_height) || opt.image_width <= 0 || opt.image_height <= 0) {
      std::fprintf(stderr, "import: --image-size needs WxH, e.g. 640x480\n");
      return 2;
    }
  } else if (!camera.empty()) {
    CameraModel cam;
    if (!camera_preset(camera, cam) && !read_camera_csv(camera, cam, diag)) {
      diag.print();
      return 1;
    }
    opt.image_width = cam.K.width;
    opt.image_height = cam.K.height;
  }
  if (!rgb_list.empty() && !stem_times_from_rgb_list(rgb_list, opt.stem_times, diag)) {
    diag.print();
    return 1;
  }
  std::vector<DetectionRow> rows;
  bool ok = false;
  if (kind == "yolo") ok = import_yolo(input, opt, rows, diag);
  if (kind == "oaslam") ok = import_oaslam(input, opt, rows, diag);
  if (kind == "eao") ok = import_eao(input, opt, rows, diag);
  if (kind == "ellipsoid") ok = import_ellipsoid(input, opt, rows, diag);
  diag.print();
  if (!ok || !diag.ok(strict)) {
    std::fprintf(stderr, "import: %zu error(s), %zu warning(s)%s; %s not written\n", diag.errors(), diag.warnings(),
                 strict ? " (--strict)" : "", output.c_str());
    return 1;
  }
  std::string err;
  if (!write_detections_csv(output, rows, &err)) {
    std::fprintf(stderr, "import: %s\n", err.c_str());
    return 1;
  }
  std::set<std::int64_t> frames;
  for (const auto& r : rows) frames.insert(r.t_ns);
  std::printf("imported %zu detections in %zu frames -> %s (%zu warning(s))\n", rows.size(), frames.size(),
              output.c_str(), diag.warnings());
  return 0;
}

}  // namespace objslam::sim
