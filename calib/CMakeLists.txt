# mrloc::calib: an interface target until the image stages land (see calib/README.md).
add_library(mrloc_calib INTERFACE)
add_library(mrloc::calib ALIAS mrloc_calib)
target_link_libraries(mrloc_calib INTERFACE mrloc::estimate)
