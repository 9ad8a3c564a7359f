%YAML:1.0
---
# mrloc camera (OpenCV calibration format; docs/calibration.md). Pixel centres at integers.
camera_name: "overhead"
image_width: 1280
image_height: 960
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 800, 0., 639.5, 0., 800, 479.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 0
   dt: d
   data: [  ]
