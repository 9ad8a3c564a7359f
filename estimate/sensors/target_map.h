// The rig: where each robot's camera and tags sit on its body (calib/target_map_io.h reads it).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "estimate/lie/se3.h"

namespace mrloc {

// One printed tag. Tag frame: origin at the tag centre, x to the right and y up as the tag is
// read from the front, z out of the printed face (OpenCV's SOLVEPNP_IPPE_SQUARE convention).
struct TagSpec {
  int id = -1;
  int robot = 0;       // owner; robot 0 is the world (floor) frame: tags at known floor positions
  double size = 0;     // edge of the black square whose corners the detector finds, metres
  SE3 T_target_tag;    // maps tag-frame points into the owner's target frame
};

// One robot's extrinsics.
struct RobotRig {
  int robot = 0;
  bool has_camera = false;
  SE3 T_body_cam;      // maps camera-frame points into the body frame (OpenCV camera axes)
  SE3 T_body_target;   // maps target-frame points into the body frame
};

struct TargetMap {
  std::string family = "tag36h11";  // one apriltag family for every tag
  std::map<int, TagSpec> tags;      // by tag id
  std::map<int, RobotRig> robots;   // by robot; robot 0 (the floor) has T_body_target = identity

  const TagSpec* FindTag(int id) const {
    auto it = tags.find(id);
    return it == tags.end() ? nullptr : &it->second;
  }
  const RobotRig* FindRobot(int robot) const {
    auto it = robots.find(robot);
    return it == robots.end() ? nullptr : &it->second;
  }
  std::vector<int> TagsOf(int robot) const {
    std::vector<int> ids;
    for (const auto& [id, t] : tags) if (t.robot == robot) ids.push_back(id);
    return ids;
  }
  // T_body_tag: tag-frame points into the owner's body frame.
  SE3 T_body_tag(const TagSpec& t) const {
    const RobotRig* r = FindRobot(t.robot);
    return r ? r->T_body_target * t.T_target_tag : t.T_target_tag;
  }
};

}  // namespace mrloc
