# The bundled sample run (datasets/sample/run), made with
#   mrloc simulate --config datasets/sample/sample.yaml --trials 1 --seed 1 --out /tmp/s && mv /tmp/s/trial_0000 datasets/sample/run
# The paper's two-robot experiment (configs/knuth2013/experiment.yaml), 12 s long, JPEG images.
recorded_run:
  robots: 2
  duration: 12
  dt: 0.2
  image_format: jpg
  jpeg_quality: 80
