#pragma once
// The commands of the `objslam` program that the test suites drive directly,
// and the options of `objslam run` that `objslam bench paper` shares. Each
// parses its command line with cli::Parser (objslam/apps/cli.hpp).
//
// OpenCV-free (objslam_commands, also cross-built): run options, import;
// priors_command needs sim/llm and is only in the native build.
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "objslam/apps/cli.hpp"
#include "objslam/sim/runner.hpp"

namespace objslam::apps {

/// Adds the options of `objslam run` (all but --dataset and --out) to p,
/// each writing to *opt (which must outlive the parse).
void add_run_options(cli::Parser& p, sim::RunOptions* opt);
/// --param KEY=VALUE (repeatable, in order) into *params: the one run option
/// that `objslam bench paper` takes too.
void add_param_option(cli::Parser& p, std::vector<std::pair<std::string, double>>* params);
/// The help lines of add_run_options, with the list of --param names.
std::string run_options_help();

/// `objslam import yolo|oaslam|eao|ellipsoid INPUT [-o FILE] [--names FILE]
///  [--image-size WxH] [--camera C] [--rgb-list FILE] [--min-score S]
///  [--strict]` (argv[0] == "import"). Diagnostics go to stderr, a one-line
/// summary to stdout. Returns 0 on success, 1 on errors (or warnings with
/// --strict; nothing is written then), 2 on usage errors.
int run_import_command(int argc, char** argv);

/// `objslam priors <prompt|check|generate|eval> ...`; argv[0] == "priors".
/// Writes results to out and problems to err; returns the exit code
/// (0 ok, 1 failure / invalid table, 2 usage).
int priors_command(int argc, char** argv, std::FILE* out, std::FILE* err);

}  // namespace objslam::apps
