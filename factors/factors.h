// Everything in the factors module.
#ifndef SWARMFUSE_FACTORS_FACTORS_H_
#define SWARMFUSE_FACTORS_FACTORS_H_

#include "factors/detection_factor.h"
#include "factors/height_factor.h"
#include "factors/jacobian_mode.h"
#include "factors/loss.h"
#include "factors/noise.h"
#include "factors/pose_prior_factor.h"
#include "factors/uwb_range_factor.h"
#include "factors/vio_motion_factor.h"

#endif  // SWARMFUSE_FACTORS_FACTORS_H_
