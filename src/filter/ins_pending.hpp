// A measurement waiting for the IMU to reach its time (InsEstimator's queue; private to the filter).
#pragma once

#include "gilnav/filter/ins_estimator.hpp"

namespace gilnav {

struct InsEstimator::Pending {
  enum Kind { kGnss, kFix, kLidar } kind = kGnss;
  GpsTime t;
  ObsEpoch obs;
  PositionFix fix;
  LidarSweep sweep;
};

}  // namespace gilnav
