// CLI smoke tests of the image stages on rendered images written as PNG and JPEG: mrloc detect
// (onboard and overhead), mrloc calibrate intrinsics and overhead, and their bad-input handling.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "calib/camera_io.h"
#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "datasets/render/renderer.h"
#include "detect/apriltag.h"
#include "detect/synthetic.h"

namespace mrloc {
namespace {

using test::Q;
using test::RunMrloc;
using test::TempDir;
using test::WriteText;

const Mat3 kFlip = (Mat3() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();

int CountLines(const std::filesystem::path& p) {
  const std::string s = test::ReadText(p);
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// Robot 1 looks along its body x; robot 2's target (one tag, id 5) faces it.
struct OnboardScene {
  PinholeCamera cam = test::Camera640();
  TargetMap map;
  OnboardScene() {
    map.robots[1].robot = 1;
    map.robots[1].has_camera = true;
    map.robots[1].T_body_cam = SE3(SO3::FromMatrix((Mat3() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished()), Vec3(0.1, 0, 0.3));
    map.robots[2].robot = 2;
    map.robots[2].T_body_target = SE3(SO3::FromMatrix((Mat3() << 0, 0, -1, -1, 0, 0, 0, 1, 0).finished()), Vec3(0, 0, 0.3));
    map.tags[5] = TagSpec{5, 2, 0.16, SE3()};
  }
};

TEST(ImageCli, DetectOnboardWithBadFrames) {
  TempDir tmp;
  OnboardScene s;
  WriteCamera(tmp / "cam.yaml", s.cam);
  WriteTargetMap(tmp / "targets.yaml", s.map);
  TagFamily family("tag36h11");
  Renderer renderer(s.cam);
  std::string list = "t,file\n";
  std::vector<SE3> truth;  // T_B1B2 per good frame
  for (int i = 0; i < 5; ++i) {
    // Robot 2 ahead of robot 1, 1.5–2.3 m, turned a little.
    const SE3 T_b1_b2(SO3::FromAxisAngle(Vec3::UnitZ(), 0.1 * i), Vec3(1.5 + 0.2 * i, 0.1 * i - 0.2, 0));
    truth.push_back(T_b1_b2);
    const SE3 T_cam_world = s.map.robots[1].T_body_cam.Inverse();  // world = body 1
    std::vector<TexturedQuad> quads;
    AppendRobotTags(s.map, family, 2, T_b1_b2, &quads);
    ImageEffects fx;
    fx.noise_sigma = 2;
    fx.seed = static_cast<uint64_t>(i);
    const cv::Mat img = renderer.Render(T_cam_world.Inverse(), quads, fx);
    const std::string name = i == 3 ? "f3.jpg" : "f" + std::to_string(i) + ".png";
    cv::imwrite((tmp / name).string(), img, {cv::IMWRITE_JPEG_QUALITY, 95});
    list += std::to_string(0.2 * i + 0.01) + "," + name + "\n";
  }
  // An unknown tag, a corrupt file, a missing file.
  cv::imwrite((tmp / "unknown.png").string(),
              renderer.Render(SE3(), {TagQuad(family, 30, 0.16, SE3(SO3::FromMatrix(kFlip), Vec3(0, 0, 1)))}));
  list += "1.0,unknown.png\n";
  WriteText(tmp / "corrupt.png", "this is not a PNG file");
  list += "1.2,corrupt.png\n1.4,gone.png\n";
  WriteText(tmp / "images.csv", list);

  const auto r = RunMrloc("detect " + Q(tmp / "images.csv") + " --camera " + Q(tmp / "cam.yaml") + " --targets " +
                          Q(tmp / "targets.yaml") + " --observer 1 --dt 0.2 --jobs 2 --out " + Q(tmp / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("gone.png: file not found"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("corrupt.png: not a readable"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown.png: 1 detection(s) of tags not in the target map"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("8 frames (1 missing, 1 unreadable, 0 without tags), 6 tags (1 unknown), 5 poses"),
            std::string::npos) << r.err;
  // Every frame is accounted for in frames.csv.
  CsvReader f(tmp / "out" / "frames.csv", {"t", "file", "status", "tags", "unknown_tags", "poses", "rms_px", "ambiguous"});
  std::map<std::string, std::string> status;
  while (f.Next()) status[std::string(f.Str(1))] = std::string(f.Str(2));
  EXPECT_EQ(status.size(), 8u);
  EXPECT_EQ(status["gone.png"], "missing");
  EXPECT_EQ(status["corrupt.png"], "unreadable");
  EXPECT_EQ(status["f3.jpg"], "ok");
  // inter_robot.csv: pose rows at k = 0..4 within 1 % of the distance.
  CsvReader ir(tmp / "out" / "inter_robot.csv", {"k", "observer", "target", "type", "x", "y", "z", "qw", "qx", "qy", "qz", "d"});
  int rows = 0;
  while (ir.Next()) {
    const int k = ir.Int(0);
    ASSERT_GE(k, 0);
    ASSERT_LT(k, 5);
    EXPECT_EQ(ir.Int(1), 1);
    EXPECT_EQ(ir.Int(2), 2);
    EXPECT_EQ(ir.Str(3), "pose");
    const Vec3 t(ir.Double(4), ir.Double(5), ir.Double(6));
    EXPECT_LT((t - truth[k].translation()).norm(), 0.01 * truth[k].translation().norm()) << k;
    EXPECT_EQ(ir.num_cells(), 12u + 21u);  // + covariance, upper triangle
    EXPECT_GT(ir.Double(12), 0);            // var x
    ++rows;
  }
  // Ambiguous poses (counted in the summary) stay out of inter_robot.csv.
  const auto pos = r.err.find(" ambiguous,");
  ASSERT_NE(pos, std::string::npos);
  const int ambiguous = std::stoi(r.err.substr(r.err.rfind(' ', pos - 1) + 1));
  EXPECT_EQ(rows, 5 - ambiguous) << r.err;
  EXPECT_LE(ambiguous, 1);
  EXPECT_EQ(CountLines(tmp / "out" / "detections.csv"), 1 + 6);
  EXPECT_NE(test::ReadText(tmp / "out" / "detect.yaml").find("unreadable: 1"), std::string::npos);

  // The estimators take the detect stage's inter_robot.csv as it is (covariance columns and all):
  // robot 1 stands still at the origin, robot 2 moves with exact odometry.
  auto pose_cells = [](const SE3& T) {
    const Eigen::Quaterniond q = T.rotation().ToQuaternion();
    char buf[256];
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", T.translation().x(),
                  T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z());
    return std::string(buf);
  };
  std::string initial = "robot,x,y,z,qw,qx,qy,qz\n1," + pose_cells(SE3()) + "\n2," + pose_cells(truth[0]) + "\n";
  std::string inter_time = "k,robot,x,y,z,qw,qx,qy,qz\n";
  std::string truth_csv = "k,robot,x,y,z,qw,qx,qy,qz\n";
  for (int k = 0; k < 5; ++k) {
    if (k > 0) {
      inter_time += std::to_string(k) + ",1," + pose_cells(SE3()) + "\n";
      inter_time += std::to_string(k) + ",2," + pose_cells(truth[k - 1].Inverse() * truth[k]) + "\n";
    }
    truth_csv += std::to_string(k) + ",1," + pose_cells(SE3()) + "\n" + std::to_string(k) + ",2," + pose_cells(truth[k]) + "\n";
  }
  WriteText(tmp / "out" / "initial.csv", initial);
  WriteText(tmp / "out" / "inter_time.csv", inter_time);
  WriteText(tmp / "out" / "truth.csv", truth_csv);
  const auto e = RunMrloc("estimate " + Q(tmp / "out") + " --estimator rpgo --out " + Q(tmp / "est.csv"));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto v = RunMrloc("evaluate --truth " + Q(tmp / "out" / "truth.csv") + " --estimates " + Q(tmp / "est.csv") +
                          " --out " + Q(tmp / "eval"));
  ASSERT_EQ(v.exit_code, 0) << v.err;
  CsvReader errs(tmp / "eval" / "errors.csv", {"trial", "k", "robot", "ex", "ey", "ez", "e_pos", "e_rot"});
  int n = 0;
  while (errs.Next()) {
    EXPECT_LT(errs.Double(6), 0.02) << "k " << errs.Int(1) << " robot " << errs.Int(2);
    ++n;
  }
  EXPECT_EQ(n, 10);
}

TEST(ImageCli, DetectBadInputs) {
  TempDir tmp;
  OnboardScene s;
  WriteCamera(tmp / "cam.yaml", s.cam);
  WriteTargetMap(tmp / "targets.yaml", s.map);
  WriteText(tmp / "images.csv", "t,file\n0,a.png\n");
  const std::string base = " --targets " + Q(tmp / "targets.yaml") + " --out " + Q(tmp / "out");
  // A camera file with a wrong matrix size.
  WriteText(tmp / "bad_cam.yaml", "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 2\n  cols: 3\n  data: [1,0,0,0,1,0]\n");
  auto r = RunMrloc("detect " + Q(tmp / "images.csv") + " --camera " + Q(tmp / "bad_cam.yaml") + " --observer 1" + base);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("camera_matrix is 2x3, expected 3x3"), std::string::npos) << r.err;
  // Neither or both modes.
  r = RunMrloc("detect " + Q(tmp / "images.csv") + " --camera " + Q(tmp / "cam.yaml") + base);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exactly one of --observer"), std::string::npos) << r.err;
  // An observer without a camera.
  r = RunMrloc("detect " + Q(tmp / "images.csv") + " --camera " + Q(tmp / "cam.yaml") + " --observer 2" + base);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("robot 2 has no T_body_cam"), std::string::npos) << r.err;
  // A malformed image list.
  WriteText(tmp / "bad.csv", "t,file\nnot-a-time,a.png\n");
  r = RunMrloc("detect " + Q(tmp / "bad.csv") + " --camera " + Q(tmp / "cam.yaml") + " --observer 1" + base);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.csv:2"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
}

TEST(ImageCli, CalibrateOverheadThenGroundTruth) {
  TempDir tmp;
  PinholeCamera cam;
  cam.width = 1280; cam.height = 960; cam.fx = cam.fy = 800; cam.cx = 639.5; cam.cy = 479.5;
  const SE3 T_world_cam(SO3::FromMatrix(kFlip), Vec3(0.05, 0.1, 4.0));
  TargetMap map;
  map.robots[0].robot = 0;
  int id = 100;
  for (double x : {-1.7, 1.7})
    for (double y : {-1.7, 1.7}) { map.tags[id] = TagSpec{id, 0, 0.3, SE3(SO3(), Vec3(x, y, 0))}; ++id; }
  map.robots[1].robot = 1;
  map.robots[1].T_body_target = SE3(SO3(), Vec3(0, 0, 0.3));
  map.tags[1] = TagSpec{1, 1, 0.2, SE3()};
  WriteCamera(tmp / "overhead_cam.yaml", cam);
  WriteTargetMap(tmp / "targets.yaml", map);
  TagFamily family("tag36h11");
  Renderer renderer(cam);
  std::string list = "t,file\n";
  std::vector<SE3> bodies;
  for (int i = 0; i < 3; ++i) {
    const SE3 T_world_body(SO3::FromAxisAngle(Vec3::UnitZ(), 0.5 * i), Vec3(-0.5 + 0.3 * i, 0.2 * i, 0));
    bodies.push_back(T_world_body);
    std::vector<TexturedQuad> quads{PlainQuad(5, 5, 170, SE3())};
    for (int f = 100; f < 104; ++f) quads.push_back(TagQuad(family, f, 0.3, map.tags[f].T_target_tag));
    AppendRobotTags(map, family, 1, T_world_body, &quads);
    ImageEffects fx;
    fx.noise_sigma = 2;
    fx.seed = static_cast<uint64_t>(i);
    cv::imwrite((tmp / ("o" + std::to_string(i) + ".png")).string(), renderer.Render(T_world_cam, quads, fx));
    list += std::to_string(0.2 * i) + ",o" + std::to_string(i) + ".png\n";
  }
  WriteText(tmp / "overhead.csv", list);
  auto r = RunMrloc("calibrate overhead " + Q(tmp / "o0.png") + " " + Q(tmp / "o1.png") + " --camera " +
                    Q(tmp / "overhead_cam.yaml") + " --targets " + Q(tmp / "targets.yaml") + " --out " + Q(tmp / "overhead.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const OverheadCalibration oc = ReadOverhead(tmp / "overhead.yaml");
  EXPECT_LT((oc.T_world_cam.translation() - T_world_cam.translation()).norm(), 0.01);
  r = RunMrloc("detect " + Q(tmp / "overhead.csv") + " --camera " + Q(tmp / "overhead_cam.yaml") + " --targets " +
               Q(tmp / "targets.yaml") + " --overhead " + Q(tmp / "overhead.yaml") + " --dt 0.2 --out " + Q(tmp / "gt"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  CsvReader t(tmp / "gt" / "truth.csv", {"k", "robot", "x", "y", "z", "qw", "qx", "qy", "qz"});
  int n = 0;
  while (t.Next()) {
    const int k = t.Int(0);
    EXPECT_EQ(t.Int(1), 1);
    EXPECT_LT(std::hypot(t.Double(2) - bodies[k].translation().x(), t.Double(3) - bodies[k].translation().y()), 0.005);
    EXPECT_EQ(t.Double(4), 0.0);
    ++n;
  }
  EXPECT_EQ(n, 3);
  // No floor tags in view: a clear error.
  const cv::Mat blank(960, 1280, CV_8UC1, cv::Scalar(128));
  cv::imwrite((tmp / "blank.png").string(), blank);
  r = RunMrloc("calibrate overhead " + Q(tmp / "blank.png") + " --camera " + Q(tmp / "overhead_cam.yaml") +
               " --targets " + Q(tmp / "targets.yaml") + " --out " + Q(tmp / "o2.yaml"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no floor tag"), std::string::npos) << r.err;
}

TEST(ImageCli, CalibrateIntrinsics) {
  TempDir tmp;
  const PinholeCamera truth = test::Camera640(true);
  Renderer renderer(truth);
  std::string args;
  const double tilts[][2] = {{0.3, 0.0}, {-0.3, 0.1}, {0.0, 0.35}, {0.1, -0.35}, {0.25, 0.25}, {-0.2, -0.25}, {0, 0}};
  for (int i = 0; i < 7; ++i) {
    const Mat3 R = kFlip * Eigen::AngleAxisd(tilts[i][0], Vec3::UnitX()).toRotationMatrix() *
                   Eigen::AngleAxisd(tilts[i][1], Vec3::UnitY()).toRotationMatrix();
    const SE3 T(SO3::FromMatrix(R), Vec3(0.02 * (i % 3) - 0.02, 0.01 * (i % 2), 0.6));
    ImageEffects fx;
    fx.noise_sigma = 1;
    fx.background = 90;
    const std::string name = "board" + std::to_string(i) + ".png";
    cv::imwrite((tmp / name).string(), renderer.Render(SE3(), {ChessboardQuad(9, 6, 0.03, T)}, fx));
    args += " " + Q(tmp / name);
  }
  WriteText(tmp / "broken.png", "garbage");
  args += " " + Q(tmp / "broken.png");
  const auto r = RunMrloc("calibrate intrinsics" + args + " --board chessboard:9x6:0.03 --out " + Q(tmp / "cam.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("broken.png,0,,unreadable image"), std::string::npos) << r.out;
  const PinholeCamera c = ReadCamera(tmp / "cam.yaml");
  EXPECT_NEAR(c.fx, truth.fx, 0.01 * truth.fx);
  EXPECT_NEAR(c.cx, truth.cx, 0.01 * truth.cx);
  const std::string text = test::ReadText(tmp / "cam.yaml");
  EXPECT_NE(text.find("avg_reprojection_error"), std::string::npos);
  EXPECT_NE(text.find("rejected_views"), std::string::npos);
  const auto bad = RunMrloc("calibrate intrinsics" + args + " --board chess:9x6 --out " + Q(tmp / "x.yaml"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("is not chessboard:COLSxROWS:SQUARE"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace mrloc
