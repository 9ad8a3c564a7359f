# mrloc::detect: an interface target until the image stages land (see detect/README.md).
add_library(mrloc_detect INTERFACE)
add_library(mrloc::detect ALIAS mrloc_detect)
target_link_libraries(mrloc_detect INTERFACE mrloc::estimate)
