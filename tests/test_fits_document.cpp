// fits.json as a type (fits_document.hpp): documents of an older granflow read with their
// documented defaults, a damaged one is refused naming the key, and every fit status name
// reads back as its status. (The round trip of current documents, with bootstrap and
// steady-only entries, is checked on the fit task's own output in test_fit_task.cpp.)
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "granflow/analysis/fit_result.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/workflow/fits_document.hpp"

using namespace granflow;
using namespace granflow::workflow;
using json = nlohmann::json;

namespace {

json fixture() {
  std::ifstream in(GRANFLOW_SOURCE_DIR "/tests/data/report/study/tasks/fit-S-fixture/fits.json");
  std::stringstream s;
  s << in.rdbuf();
  return json::parse(s.str());
}

std::string refusal(const json& j) {
  try {
    fits_document_from_json(j, "w/fits.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST_CASE("a fit document of an older granflow reads with the documented defaults",
          "[report][fit]") {
  // The report fixture predates "variant", "cell_name", the plateau's "relaxed" and
  // "first_tau2", and the qualities' "chi_squared" and "p_value".
  const json j = fixture();
  REQUIRE_FALSE(j.contains("variant"));
  REQUIRE_FALSE(j["state_points"][0]["tau1"]["quality"].contains("p_value"));
  REQUIRE_FALSE(j["state_points"][0]["plateau"].contains("relaxed"));
  const FitsDocument d = fits_document_from_json(j, "fits.json");
  CHECK(d.cell == j["cell"].get<std::string>());
  CHECK(d.variant.empty());
  CHECK(d.cell_name.empty());
  REQUIRE(d.state_points.size() == j["state_points"].size());
  CHECK(d.state_points[0].plateau.relaxed);
  CHECK(std::isnan(d.state_points[0].plateau.first_tau2));
  CHECK(std::isnan(d.state_points[0].tau1.fit.quality.p_value));
  // What it has is kept: every key of the older document is in the one written again,
  // with its value.
  const json again = to_json(d);
  const json flat_keys = j.flatten();
  for (const auto& flat : flat_keys.items()) {
    INFO(flat.key());
    const json::json_pointer at(flat.key());
    REQUIRE(again.contains(at));
    if (flat.key().find("/usable") == std::string::npos) CHECK(again[at] == flat.value());
  }
  // Nulls read as NaN; the laws' values are null in the fixture (too few points).
  CHECK(std::isnan(d.laws.tau1_vs_distance.slope.value));
  CHECK_FALSE(d.laws.tau1_vs_distance.quality.usable());
  CHECK(d.has_reversals());
}

TEST_CASE("a damaged fit document is refused naming the file and the key", "[report][fit]") {
  json j = fixture();
  j["state_points"][1]["tau2"]["quality"].erase("status");
  CHECK(refusal(j) == "w/fits.json: /state_points/1/tau2/quality/status is missing");
  j = fixture();
  j["state_points"][0]["maximum"]["quality"]["status"] = "fine";
  CHECK(refusal(j) ==
        "w/fits.json: /state_points/0/maximum/quality/status is an unknown fit status 'fine'");
  j = fixture();
  j["collapse"]["points"] = -3;
  CHECK(refusal(j) == "w/fits.json: /collapse/points is not a count (an integer >= 0)");
  j = fixture();
  j["steady"]["phi_of_I"]["m"]["value"] = "0.3";
  CHECK(refusal(j) == "w/fits.json: /steady/phi_of_I/m/value is not a number");
  CHECK(refusal(json::array()) == "w/fits.json: the document is not a JSON object");
}

TEST_CASE("every fit status name reads back as its status", "[fit]") {
  using analysis::FitStatus;
  for (FitStatus s : {FitStatus::kOk, FitStatus::kExactlyDetermined, FitStatus::kTooFewPoints,
                      FitStatus::kInvalidInput, FitStatus::kDegenerate, FitStatus::kNotConverged,
                      FitStatus::kNoMaximum, FitStatus::kNotDecaying, FitStatus::kNotExponential,
                      FitStatus::kIllPosed}) {
    INFO(analysis::to_string(s));
    CHECK(analysis::fit_status_from_string(analysis::to_string(s)) == s);
  }
  CHECK_FALSE(analysis::fit_status_from_string("unknown").has_value());
}
