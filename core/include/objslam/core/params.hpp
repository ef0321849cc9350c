#pragma once
// The one parameter struct of the core, with documented defaults (the
// paper's ranges). Each area owns its part; Params aggregates them so a user
// sets everything in one place.
#include "objslam/core/factors/factor_params.hpp"
#include "objslam/core/frontend/frontend_params.hpp"
#include "objslam/core/pipeline/pipeline_params.hpp"
#include "objslam/core/solver/solver_params.hpp"

namespace objslam {

struct Params {
  FactorParams factor;
  SolverParams solver;
  FrontendParams frontend;
  PipelineParams pipeline;
};

}  // namespace objslam
