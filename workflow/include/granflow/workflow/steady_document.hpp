#pragma once
/// \file steady_document.hpp
/// steady.json, the aggregate task's document of a state point's steady run, as a type: the
/// aggregate task fills an AggregateSteady and writes it with to_json; the fit task and the
/// report's tidy data read it with read_aggregate_steady and work on the fields. JSON appears
/// only at the file edge, here. The steady run's statistics are the typed SteadyShearResult
/// (geometry/steady_sampler.hpp), its sections under "steady" and its profiles beside them.
///
/// Keys: label, H, density, half_periods, phi_G_flowing, steady {walls, central, global},
/// profiles {y, name: {mean, sem}}. A NaN is written as null and read back as NaN. Documents
/// written before phi_G_flowing existed read it as NaN (not measured); any other missing key
/// is an InputError naming the file and the key's JSON pointer.
#include <cstddef>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "granflow/geometry/steady_sampler.hpp"
#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

/// The whole of steady.json.
struct AggregateSteady {
  std::string label;             ///< the state point's label
  double height = 0.0;           ///< "H": the flow height of the steady run's cell, in d
  double density = 0.0;          ///< the grains' density (of the steady run's state)
  std::size_t half_periods = 0;  ///< half periods folded by the aggregate (0: steady only)
  /// "phi_G_flowing": the flowing disks' area N <a> / (L H) (the steady run's phi_G counts all
  /// disk area between the wall faces); NaN in documents from before it was written.
  double phi_g_flowing = std::numeric_limits<double>::quiet_NaN();
  /// The steady run's walls, central and global ("steady") and profiles ("profiles").
  SteadyShearResult steady;
};

nlohmann::json to_json(const AggregateSteady& s);
/// The inverse of to_json; \a source names the document in errors.
AggregateSteady aggregate_steady_from_json(const nlohmann::json& j, const std::string& source);
/// Reads and parses \a path (an InputError names it when it is not a steady document).
AggregateSteady read_aggregate_steady(const FileSystem& fs, const std::string& path);

}  // namespace granflow::workflow
