# mrloc process: measurement set of recorded run m7
# Steps k = 0..99 of MR.CLAM Dataset 7 (mrloc import mrclam MRCLAM_Dataset7 --dt 0.2, then
# mrloc process --variants pose; every CSV cut at k < 100), for
# Dataset7.RpgoIncrementalConvergesOnEveryStep (tests/estimate/test_incremental_chain.cpp).
robots: 5
steps: 100
dt: 0.2
t0: 1248446190.755
source: m7
