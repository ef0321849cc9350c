// `objslam priors`: prompt, check, generate (LLM) and eval of priors tables.
// The implementation lives in apps/commands (objslam::apps::priors_command) so the
// tests drive the same code.
#include <cstdio>

#include "command.hpp"
#include "objslam/apps/commands.hpp"

namespace {
int run(int argc, char** argv) { return objslam::apps::priors_command(argc, argv, stdout, stderr); }
objslam::apps::CommandRegistrar reg("priors", "LLM size/orientation priors: prompt, check, generate, eval", &run);
}  // namespace
