// Bad measurement sets (tests/data/tiny with one file broken) and the error each must give;
// shared by the library test (datasets/test_measurement_io.cpp) and the CLI test
// (pipeline/test_io_cli.cpp).
#pragma once

#include <gtest/gtest.h>

#include "common/test_util.h"

namespace mrloc::test {

namespace fs = std::filesystem;

struct BadCase {
  std::string name;
  std::string file;     // file to replace ("" = none) or remove ("-name")
  std::string content;  // its new content
  std::string message;  // expected substring of the error, starting at the file name
};

inline std::string Tiny(const std::string& file) { return ReadText(TestData("tiny") / file); }

// Replaces the `n`th line (1-based) of `text`.
inline std::string ReplaceLine(std::string text, int n, const std::string& line) {
  std::size_t b = 0;
  for (int i = 1; i < n; ++i) b = text.find('\n', b) + 1;
  const std::size_t e = text.find('\n', b);
  return text.replace(b, e - b, line);
}

inline std::vector<BadCase> BadCases() {
  const std::string ir = Tiny("inter_robot.csv");
  const std::string it = Tiny("inter_time.csv");
  const std::string in = Tiny("initial.csv");
  return {
      {"missing_file", "-inter_time.csv", "", "inter_time.csv: file not found"},
      {"empty_file", "inter_robot.csv", "", "inter_robot.csv: empty file"},
      {"wrong_header", "initial.csv", ReplaceLine(in, 2, "robot,x,y,z,qx,qw,qy,qz"),
       "initial.csv:2: wrong header 'robot,x,y,z,qx,qw,qy,qz', expected 'robot,x,y,z,qw,qx,qy,qz'"},
      {"non_number", "inter_time.csv", ReplaceLine(it, 2, "1,1,abc,0,0,1,0,0,0"),
       "inter_time.csv:2: column 'x': 'abc' is not a number"},
      {"non_integer_step", "inter_time.csv", ReplaceLine(it, 2, "1.5,1,1,0,0,1,0,0,0"),
       "inter_time.csv:2: column 'k': '1.5' is not a whole number"},
      {"nan", "inter_robot.csv", ReplaceLine(ir, 5, "2,1,2,position,nan,2,1,,,,,"),
       "inter_robot.csv:5: column 'x': 'nan' is not finite"},
      {"inf", "inter_time.csv", ReplaceLine(it, 3, "1,2,1,-inf,0,0.70710678118654752,0,0,0.70710678118654752"),
       "inter_time.csv:3: column 'y': '-inf' is not finite"},
      {"non_unit_quaternion", "initial.csv", ReplaceLine(in, 3, "1,0,0,0,1.1,0,0,0"),
       "initial.csv:3: quaternion (qw,qx,qy,qz) has norm 1.1000000000000001, not 1"},
      {"bearing_not_unit", "inter_robot.csv", ReplaceLine(ir, 6, "2,2,1,bearing,0.5,0,0,,,,,"),
       "inter_robot.csv:6: bearing (x,y,z) has norm 0.5, not 1"},
      {"negative_distance", "inter_robot.csv", ReplaceLine(ir, 3, "1,2,1,distance,,,,,,,,-1"),
       "inter_robot.csv:3: distance d = -1 is negative"},
      {"unknown_type", "inter_robot.csv", ReplaceLine(ir, 3, "1,2,1,velocity,,,,,,,,1"),
       "inter_robot.csv:3: unknown type 'velocity' (known: pose, orientation, position, bearing, distance)"},
      {"unused_cell_filled", "inter_robot.csv", ReplaceLine(ir, 3, "1,2,1,distance,1,,,,,,,1"),
       "inter_robot.csv:3: cell 'x' must be empty for type distance"},
      {"robot_not_in_initial_inter_robot", "inter_robot.csv", ReplaceLine(ir, 4, "1,3,2,orientation,,,,0,0,0,1,"),
       "inter_robot.csv:4: robot 3 does not appear in initial.csv"},
      {"robot_not_in_initial_inter_time", "inter_time.csv", ReplaceLine(it, 3, "1,7,1,0,0,1,0,0,0"),
       "inter_time.csv:3: robot 7 does not appear in initial.csv"},
      {"robot_not_in_initial_truth", "truth.csv", ReplaceLine(Tiny("truth.csv"), 7, "2,5,0,2,1,0,0,0,1"),
       "truth.csv:7: robot 5 does not appear in initial.csv"},
      {"step_out_of_order_inter_robot", "inter_robot.csv",
       "k,observer,target,type,x,y,z,qw,qx,qy,qz,d\n2,1,2,position,2,2,1,,,,,\n1,2,1,distance,,,,,,,,2\n",
       "inter_robot.csv:3: step k = 1 after k = 2: rows must be in non-decreasing k"},
      {"step_out_of_order_inter_time", "inter_time.csv",
       "k,robot,x,y,z,qw,qx,qy,qz\n2,1,1,0,0,1,0,0,0\n2,2,1,0,0,1,0,0,0\n1,1,1,0,0,1,0,0,0\n",
       "inter_time.csv:2: robot 1 has no row for k = 1"},
      {"step_decreasing_inter_time", "inter_time.csv",
       "k,robot,x,y,z,qw,qx,qy,qz\n1,1,1,0,0,1,0,0,0\n1,2,1,0,0,1,0,0,0\n2,1,1,0,0,1,0,0,0\n2,2,1,0,0,1,0,0,0\n1,1,1,0,0,1,0,0,0\n",
       "inter_time.csv:6: step k = 1 after k = 2"},
      {"step_zero_inter_time", "inter_time.csv", ReplaceLine(it, 2, "0,1,1,0,0,1,0,0,0"),
       "inter_time.csv:2: step k = 0 must be >= 1"},
      {"missing_inter_time_row", "inter_time.csv",
       "k,robot,x,y,z,qw,qx,qy,qz\n1,1,1,0,0,1,0,0,0\n1,2,1,0,0,1,0,0,0\n2,1,1,0,0,1,0,0,0\n",
       "inter_time.csv: robot 2 has no row for k = 2"},
      {"missing_inter_time_step", "inter_time.csv",
       "k,robot,x,y,z,qw,qx,qy,qz\n1,1,1,0,0,1,0,0,0\n1,2,1,0,0,1,0,0,0\n3,1,1,0,0,1,0,0,0\n3,2,1,0,0,1,0,0,0\n",
       "inter_time.csv:4: robot 1 has no row for k = 2"},
      {"duplicate_inter_time", "inter_time.csv", ReplaceLine(it, 3, "1,1,1,0,0,1,0,0,0"),
       "inter_time.csv:3: duplicate row for robot 1 at k = 1"},
      {"duplicate_truth", "truth.csv", ReplaceLine(Tiny("truth.csv"), 3, "0,1,0,1,0,1,0,0,0"),
       "truth.csv:3: duplicate row for robot 1 at k = 0"},
      {"inter_robot_after_last_step", "inter_robot.csv", ReplaceLine(ir, 6, "3,2,1,distance,,,,,,,,1"),
       "inter_robot.csv:6: step k = 3 is after the last inter-time step 2"},
      {"self_observation", "inter_robot.csv", ReplaceLine(ir, 3, "1,2,2,distance,,,,,,,,1"),
       "inter_robot.csv:3: observer and target are both robot 2"},
      {"too_few_cells", "inter_robot.csv", ReplaceLine(ir, 3, "1,2,1,distance,,,,,,"),
       "inter_robot.csv:3: expected 12 cells, found 10"},
      {"duplicate_robot_initial", "initial.csv", ReplaceLine(in, 4, "1,0,1,0,1,0,0,0"),
       "initial.csv:4: duplicate robot 1"},
      {"robot_id_zero", "initial.csv", ReplaceLine(in, 4, "0,0,1,0,1,0,0,0"),
       "initial.csv:4: robot id 0 must be >= 1"},
  };
}


class BadInput : public ::testing::TestWithParam<BadCase> {
 protected:
  void SetUp() override {
    CopyDir(TestData("tiny"), dir());
    const BadCase& c = GetParam();
    if (c.file.starts_with("-")) {
      fs::remove(dir() / c.file.substr(1));
    } else if (!c.file.empty()) {
      WriteText(dir() / c.file, c.content);
    }
  }
  fs::path dir() const { return tmp_ / "set"; }
  TempDir tmp_;
};

}  // namespace mrloc::test
