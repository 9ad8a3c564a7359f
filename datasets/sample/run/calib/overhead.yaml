%YAML:1.0
---
# mrloc overhead camera pose (docs/calibration.md): overhead-camera points into the
# world (floor) frame, [x, y, z, qw, qx, qy, qz].
T_world_cam: [ 1.2000000000000002, 0.75, 4.5, 0, 1, 0, 0 ]
rms_px: 0
images: 0
floor_tags: [  ]
