// Builds a wall cell, runs a few steps, validates the quick manifest's schema: the
// libraries and their headers, used from outside the granflow tree.
#include <cstdio>

#include "granflow/engine/protocols.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/workflow/manifest.hpp"

int main() {
  granflow::WallCellSpec spec;
  spec.flowing = 50;
  spec.length = 10.0;
  granflow::Material m;
  m.stiffness = 1e5;
  granflow::Simulation sim(granflow::make_wall_cell(spec), granflow::ContactModel::make(m));
  sim.run(10);
  std::printf("flowing %zu, schema keys %zu\n", sim.flowing_count(),
              granflow::workflow::manifest_schema().size());
  return sim.flowing_count() == 50 ? 0 : 1;
}
