#pragma once
// All factors of objslam (paper Eq. (1)-(3)).
#include "objslam/core/factors/box_factor.hpp"
#include "objslam/core/factors/centroid_obs.hpp"
#include "objslam/core/factors/centroid_prior.hpp"
#include "objslam/core/factors/depth_obs.hpp"
#include "objslam/core/factors/factor_params.hpp"
#include "objslam/core/factors/odometry_factor.hpp"
#include "objslam/core/factors/orientation_prior.hpp"
#include "objslam/core/factors/robust.hpp"
#include "objslam/core/factors/size_prior.hpp"
