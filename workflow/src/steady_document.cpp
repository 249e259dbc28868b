// steady.json as a type, read and written only here (steady_document.hpp).
#include "granflow/workflow/steady_document.hpp"

#include "granflow/geometry/error.hpp"
#include "granflow/geometry/json_reader.hpp"

namespace granflow::workflow {

using json = nlohmann::json;

json to_json(const AggregateSteady& s) {
  return {{"label", s.label},
          {"H", s.height},
          {"density", s.density},
          {"half_periods", s.half_periods},
          {"phi_G_flowing", s.phi_g_flowing},
          {"steady",
           {{"walls", to_json(s.steady.walls)},
            {"central", to_json(s.steady.central)},
            {"global", to_json(s.steady.global)}}},
          {"profiles", profiles_to_json(s.steady)}};
}

AggregateSteady aggregate_steady_from_json(const json& j, const std::string& source) {
  const JsonReader d(j, source);
  if (!j.is_object()) d.fail("is not a JSON object");
  AggregateSteady s;
  s.label = d["label"].text();
  s.height = d["H"].number();
  s.density = d["density"].number();
  s.half_periods = d["half_periods"].count();
  if (d.has("phi_G_flowing")) s.phi_g_flowing = d["phi_G_flowing"].number();
  s.steady = steady_shear_result_from_json(d["steady"]);
  steady_profiles_from_json(d["profiles"], s.steady);
  return s;
}

AggregateSteady read_aggregate_steady(const FileSystem& fs, const std::string& path) {
  const json j = json::parse(fs.read(path), nullptr, false);
  if (j.is_discarded()) throw InputError(path + ": not valid JSON (not a steady document)");
  return aggregate_steady_from_json(j, path);
}

}  // namespace granflow::workflow
