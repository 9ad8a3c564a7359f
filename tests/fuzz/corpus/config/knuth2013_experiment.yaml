# The D-RPGO paper's experiment (Knuth & Barooah 2013, Sec. 7) as synthetic recorded runs:
# two differential-drive robots driving roughly parallel straight lines, sensors polled every
# 0.2 s, onboard cameras measuring each other's box targets, an overhead camera for ground truth.
#   mrloc simulate --config configs/knuth2013/experiment.yaml --trials 24 --out out/experiment
# Every key is documented in datasets/sim/recorded_run.h; all are listed here with their values.
recorded_run:
  robots: 2               # side by side, `spacing` apart, driving along world x
  duration: 20            # s: 100 polling steps
  dt: 0.2                 # polling period written to run.yaml, s
  speed: 0.2              # m/s
  spacing: 1.5            # m between the two lines
  yaw_rate_sigma: 0.02    # rad/s: heading wander (Ornstein–Uhlenbeck, 2 s time constant)
  speed_jitter: 0.05      # relative speed wander
  wheel_radius: 0.0975    # m, Pioneer P3-DX, as written in run.yaml
  track_width: 0.381      # m
  ticks_per_rev: 500      # encoder counts per revolution (quantisation)
  radius_error: 0.01      # the true wheel radii differ from the configured one by up to 1 % (systematic)
  slip_k: 1.0e-4          # m²/m: random slip variance of each wheel's travel
  encoder_rate: 50        # Hz, timestamps jittered ±10 %
  camera_width: 640       # onboard camera, px
  camera_height: 480
  camera_f: 600           # px
  drop_fraction: 0.1      # onboard frames not recorded
  overhead_width: 1280    # overhead camera, px
  overhead_height: 960
  overhead_f: 800         # px
  overhead_height_m: 4.5  # m above the floor
  overhead_every: 1       # an overhead frame every step
  image_noise: 2          # grey levels
  image_blur: 0.5         # px
  image_format: png       # png | jpg
  jpeg_quality: 90        # jpg only
  tag_size: 0.16          # the 4 side tags of each box target, m
  top_tag_size: 0.2       # the top tag seen by the overhead camera, m
  detect_decimate: 2      # written to run.yaml: apriltag quad_decimate of every camera (docs/run-format.md)
