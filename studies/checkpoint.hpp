#pragma once
// What the checkpoints of long runs share (md: minimizers/cgmd.hpp's binary Gear state;
// stretch: the shape after the last converged load step). Each records the settings of the run
// that wrote it, and --resume continues only a run of the same settings: a resumed run must be
// the run it continues, or its outputs would mix two studies.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "mesh/surface.hpp"

namespace erythro::studies {

// Throws erythro::Error unless `saved` (the settings in `checkpoint`) equals `settings`, naming
// the first key that differs (dotted for nested objects, e.g. 'parameters.k_bend_kBT'):
// "<checkpoint>: written by a run with other settings ('steps' differs); resume with the same
// settings, or remove it to start afresh".
void require_same_settings(const std::string& checkpoint, const nlohmann::json& saved,
                           const nlohmann::json& settings);

// A 64-bit FNV-1a hash of the positions' bytes as 16 hex digits: in a run's settings, it tells a
// checkpoint of another start network (e.g. the mesh file changed) from one of this start.
std::string positions_hash(const mesh::Points& x);

}  // namespace erythro::studies
