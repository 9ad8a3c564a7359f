// ReadG2o and G2oToMeasurementSet on a g2o file (docs/formats.md §10): whatever is imported is a
// valid measurement set, i.e. it is written and read back by mrloc's own reader without an error,
// and every pose is finite and unit.
#include "datasets/io/g2o_io.h"
#include "estimate/common/error.h"
#include "datasets/io/measurement_io.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

MRLOC_FUZZ_TARGET {
  const auto file = fuzz::WriteOne(data, size, "graph.g2o");
  const G2oGraph g = ReadG2o(file);
  for (const auto& v : g.vertices) fuzz::RequirePose(v.T_0v, "vertex");
  for (const auto& e : g.edges) fuzz::RequirePose(e.T_from_to, "edge");
  const G2oImport imp = G2oToMeasurementSet(g);
  WriteMeasurementSet(file.parent_path() / "set", imp.set);
  try {
    const MeasurementSet back = ReadMeasurementSet(file.parent_path() / "set");
    fuzz::Require(back.inter_robot.size() == g.edges.size(), "edges lost on the way back");
  } catch (const InputError& e) {
    fuzz::Require(false, std::string("the imported set does not read back: ") + e.what());
  }
}
