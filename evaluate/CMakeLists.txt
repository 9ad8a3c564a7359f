# mrloc::evaluate: error definitions, ensemble statistics, tables and plots.
add_library(mrloc_evaluate alignment.cpp bootstrap.cpp consistency.cpp crlb.cpp errors.cpp plot.cpp report.cpp tables.cpp)
add_library(mrloc::evaluate ALIAS mrloc_evaluate)
target_link_libraries(mrloc_evaluate PUBLIC mrloc::estimate PRIVATE mrloc::datasets opencv_core opencv_imgproc
                      opencv_imgcodecs mrloc_warnings)
