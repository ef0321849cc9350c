// `objslam priors`: prompt, check, generate (LLM) and eval of priors tables.
// The implementation lives in sim/llm (objslam::sim::priors_command) so the
// tests drive the same code.
#include <cstdio>

#include "objslam/sim/command.hpp"
#include "objslam/sim/llm.hpp"

namespace {
int run(int argc, char** argv) { return objslam::sim::priors_command(argc, argv, stdout, stderr); }
objslam::sim::CommandRegistrar reg("priors", "LLM size/orientation priors: prompt, check, generate, eval", &run);
}  // namespace
