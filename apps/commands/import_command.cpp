// `objslam import ...` (see objslam/apps/commands.hpp, run_import_command).
#include <cstdio>
#include <cstring>
#include <set>

#include "objslam/apps/cli.hpp"
#include "objslam/apps/commands.hpp"
#include "objslam/io/csv.hpp"
#include "objslam/sim/camera.hpp"
#include "objslam/sim/importers.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::apps {
namespace {

using namespace objslam::sim;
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

namespace {

/// What the command line asks of `objslam import`.
struct ImportCommand {
  std::string kind, input, output = "detections.csv", names, size, camera, rgb_list;
  double min_score = 0;
  bool strict = false;
};

/// Parses the command line into *cmd; -1 to go on, else the exit code (--help: 0, bad usage: 2).
int parse_import_command(int argc, char** argv, ImportCommand* cmd) {
  std::vector<std::string> words;  // KIND INPUT
  cli::Parser p("objslam import");
  p.text("-o", &cmd->output)
      .text("--output", &cmd->output)
      .text("--names", &cmd->names)
      .text("--image-size", &cmd->size)
      .text("--camera", &cmd->camera)
      .text("--rgb-list", &cmd->rgb_list)
      .value("--min-score",
             [cmd](const std::string& v, std::string* why) {
               *why = "needs a number";
               return parse_double(v, cmd->min_score);
             })
      .flag("--strict", &cmd->strict)
      .positionals(&words);
  const cli::Parser::Result r = p.parse(argc, argv);
  if (r == cli::Parser::Result::kHelp) return import_usage(stdout), 0;
  if (r == cli::Parser::Result::kError || words.size() > 2) {
    if (r == cli::Parser::Result::kError)
      p.print_error(stderr);
    else
      std::fprintf(stderr, "objslam import: unexpected argument '%s'\n", words[2].c_str());
    import_usage(stderr);
    return 2;
  }
  if (words.size() < 2) {
    import_usage(stderr);
    return 2;
  }
  cmd->kind = words[0];
  cmd->input = words[1];
  if (cmd->kind != "yolo" && cmd->kind != "oaslam" && cmd->kind != "eao" && cmd->kind != "ellipsoid") {
    std::fprintf(stderr, "objslam import: unknown kind '%s' (yolo|oaslam|eao|ellipsoid)\n", cmd->kind.c_str());
    return 2;
  }
  return -1;
}

/// The importers' options: class names, image size (--image-size or a
/// camera's), file stem times; -1 to go on, else the exit code (after printing why).
int import_options(const ImportCommand& cmd, ImportOptions* opt, Diagnostics& diag) {
  opt->min_score = cmd.min_score;
  if (!cmd.names.empty() && !read_class_names(cmd.names, opt->class_names, diag)) {
    diag.print();
    return 1;
  }
  if (!cmd.size.empty()) {
    const std::size_t x = cmd.size.find('x');
    if (x == std::string::npos || !parse_int(cmd.size.substr(0, x), opt->image_width) ||
        !parse_int(cmd.size.substr(x + 1), opt->image_height) || opt->image_width <= 0 || opt->image_height <= 0) {
      std::fprintf(stderr, "objslam import: --image-size needs WxH, e.g. 640x480\n");
      return 2;
    }
  } else if (!cmd.camera.empty()) {
    CameraModel cam;
    if (!camera_preset(cmd.camera, cam) && !read_camera_csv(cmd.camera, cam, diag)) {
      diag.print();
      return 1;
    }
    opt->image_width = cam.K.width;
    opt->image_height = cam.K.height;
  }
  if (!cmd.rgb_list.empty() && !stem_times_from_rgb_list(cmd.rgb_list, opt->stem_times, diag)) {
    diag.print();
    return 1;
  }
  return -1;
}

}  // namespace

int run_import_command(int argc, char** argv) {
  ImportCommand cmd;
  const int parsed = parse_import_command(argc, argv, &cmd);
  if (parsed >= 0) return parsed;
  Diagnostics diag;
  ImportOptions opt;
  const int prepared = import_options(cmd, &opt, diag);
  if (prepared >= 0) return prepared;
  std::vector<DetectionRow> rows;
  bool ok = false;
  if (cmd.kind == "yolo") ok = import_yolo(cmd.input, opt, rows, diag);
  if (cmd.kind == "oaslam") ok = import_oaslam(cmd.input, opt, rows, diag);
  if (cmd.kind == "eao") ok = import_eao(cmd.input, opt, rows, diag);
  if (cmd.kind == "ellipsoid") ok = import_ellipsoid(cmd.input, opt, rows, diag);
  diag.print();
  if (!ok || !diag.ok(cmd.strict)) {
    std::fprintf(stderr, "objslam import: %zu error(s), %zu warning(s)%s; %s not written\n", diag.errors(), diag.warnings(),
                 cmd.strict ? " (--strict)" : "", cmd.output.c_str());
    return 1;
  }
  Diagnostics wd;
  if (!write_detections_csv(cmd.output, rows, wd)) {
    std::fprintf(stderr, "objslam import: %s\n", wd.items().back().str().c_str());
    return 1;
  }
  std::set<std::int64_t> frames;
  for (const auto& r : rows) frames.insert(r.t_ns);
  std::printf("imported %zu detections in %zu frames -> %s (%zu warning(s))\n", rows.size(), frames.size(),
              cmd.output.c_str(), diag.warnings());
  return 0;
}

}  // namespace objslam::apps
