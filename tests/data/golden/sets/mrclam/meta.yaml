# mrloc process: measurement set of recorded run mr
robots: 2
steps: 16
dt: 0.2
t0: 100
source: tests/data/mrclam_excerpt (mrloc import mrclam, then mrloc process)
