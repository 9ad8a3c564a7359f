%YAML:1.0
---
# mrloc camera (OpenCV calibration format; docs/calibration.md). Pixel centres at integers.
camera_name: "onboard"
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 600, 0., 319.5, 0., 600, 239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 0
   dt: d
   data: [  ]
