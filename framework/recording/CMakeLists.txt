# Recorded sensor data (bench analyze): CSV, grasp description, motion filter, processing.
add_library(wb_recording STATIC csv_table.cpp recording.cpp savitzky_golay.cpp)
target_link_libraries(wb_recording PUBLIC wb_framework PRIVATE tomlplusplus::tomlplusplus)
