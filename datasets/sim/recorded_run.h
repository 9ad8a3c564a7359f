// Synthetic recorded runs (docs/run-format.md): two or more differential-drive robots on roughly
// parallel straight lines (the D-RPGO paper's experiment, Sec. 7), with wheel encoders (slip,
// wheel-radius error, quantisation, jittered timestamps), onboard camera images of the other
// robots' tag targets, and overhead-camera images of their top tags. Rendered with
// datasets/render; every file is in the formats mrloc reads.
#pragma once

#include "estimate/common/fields.h"

#include <cstdint>
#include <filesystem>
#include <string>

namespace mrloc {

enum class ImageFormat { kPng, kJpg };
inline constexpr std::string_view kImageFormatNames[] = {"png", "jpg"};
inline std::span<const std::string_view> EnumNames(ImageFormat) { return kImageFormatNames; }

struct RecordedRunOptions {
  int robots = 2;                 // robots side by side, `spacing` apart, all driving along world x
  double duration = 20.0;         // s
  double dt = 0.2;                // polling period written to run.yaml
  double speed = 0.2;             // m/s
  double spacing = 1.5;           // m between neighbouring lines
  double yaw_rate_sigma = 0.02;   // rad/s: the wander of each robot's heading (Ornstein–Uhlenbeck)
  double speed_jitter = 0.05;     // relative wander of the speed
  // Encoders
  double wheel_radius = 0.0975;   // m, as configured in run.yaml
  double track_width = 0.381;     // m
  double ticks_per_rev = 500;
  double radius_error = 0.01;     // relative: the true wheels differ from the configured radius (±, per wheel)
  double slip_k = 1e-4;           // m²/m: slip variance of each wheel's travel (also written as k_wheel)
  double encoder_rate = 50;       // Hz, with ±10 % timestamp jitter
  // Onboard cameras (each robot sees the others' box targets)
  int camera_width = 640;
  int camera_height = 480;
  double camera_f = 600;          // px
  double drop_fraction = 0.1;     // frames not recorded ("at most, but not all, times")
  // Overhead camera
  int overhead_width = 1280;
  int overhead_height = 960;
  double overhead_f = 800;        // px
  double overhead_height_m = 4.5; // m above the floor, over the middle of the paths
  int overhead_every = 1;         // an overhead frame every this many steps
  // Images
  double image_noise = 2.0;       // grey levels
  double image_blur = 0.5;        // px
  ImageFormat image_format = ImageFormat::kPng;  // png | jpg
  int jpeg_quality = 90;
  double tag_size = 0.16;         // side tags of each robot's box target, m
  double top_tag_size = 0.20;     // the top tag, for the overhead camera, m
  // Processing
  double detect_decimate = 2;     // run.yaml's run.detect_decimate (docs/run-format.md)

  void Validate() const;          // throws UsageError
  // The fields above, for config files and the values in effect (estimate/common/fields.h).
  void VisitFields(FieldVisitor& v) {
    v("robots", robots);
    v("duration", duration);
    v("dt", dt);
    v("speed", speed);
    v("spacing", spacing);
    v("yaw_rate_sigma", yaw_rate_sigma);
    v("speed_jitter", speed_jitter);
    v("wheel_radius", wheel_radius);
    v("track_width", track_width);
    v("ticks_per_rev", ticks_per_rev);
    v("radius_error", radius_error);
    v("slip_k", slip_k);
    v("encoder_rate", encoder_rate);
    v("camera_width", camera_width);
    v("camera_height", camera_height);
    v("camera_f", camera_f);
    v("drop_fraction", drop_fraction);
    v("overhead_width", overhead_width);
    v("overhead_height", overhead_height);
    v("overhead_f", overhead_f);
    v("overhead_height_m", overhead_height_m);
    v("overhead_every", overhead_every);
    v("image_noise", image_noise);
    v("image_blur", image_blur);
    v("image_format", image_format);
    v("jpeg_quality", jpeg_quality);
    v("tag_size", tag_size);
    v("top_tag_size", top_tag_size);
    v("detect_decimate", detect_decimate);
  }
};

struct RecordedRunReport {
  int steps = 0;           // K + 1
  long onboard_images = 0;
  long overhead_images = 0;
};

// Writes a run directory at `dir` (created; an existing run.yaml is overwritten). The exact truth
// at every step is written to dir/sim/truth.csv (interfaces §2 truth), for tests.
RecordedRunReport SimulateRecordedRun(const RecordedRunOptions& options, std::uint64_t seed,
                                      const std::filesystem::path& dir);

}  // namespace mrloc
