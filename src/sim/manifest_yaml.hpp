// manifest.yaml of a simulated dataset (see include/gilnav/sim/dataset.hpp); private to src/sim.
#pragma once

#include <Eigen/Core>
#include <string>

#include "gilnav/sim/dataset.hpp"

namespace gilnav {

// p_base_ecef: nullptr without a base station.
std::string manifest_yaml(const Scenario& sc, const std::string& scenario_yaml, const DatasetResult& res,
                          const Eigen::Vector3d& origin_ecef, const Eigen::Vector3d* p_base_ecef);

}  // namespace gilnav
