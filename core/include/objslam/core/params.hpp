#pragma once
// The one parameter struct of the core, with documented defaults (the
// paper's ranges). Each area owns its part; Params aggregates them so a user
// sets everything in one place.
#include "objslam/core/factors/factor_params.hpp"
#include "objslam/core/frontend/frontend_params.hpp"
#include "objslam/core/pipeline/pipeline_params.hpp"
#include "objslam/core/solver/solver_params.hpp"
#include "objslam/core/status.hpp"

#include <cstddef>

namespace objslam {

struct Params {
  FactorParams factor;
  SolverParams solver;
  FrontendParams frontend;
  PipelineParams pipeline;
};

/// Sets a numeric parameter by its field path, "part.field" (e.g.
/// "factor.k_s", "solver.window_keyframes", "pipeline.odom_noise_trans_per_m";
/// param_name() lists them). Integers and booleans (0/1) must be given
/// exactly. kNotFound for an unknown name, kInvalidInput for a non-finite or
/// ill-typed value. Ranges are not checked here: the documented ranges are in
/// each struct, and init() refuses what it cannot use.
Status set_param(Params* p, const char* key, double value);
std::size_t param_count();
const char* param_name(std::size_t i);

}  // namespace objslam
