# The SQLite results database: schema, writer, reader, merge. sqlite3 stays in the .cpp.
add_library(wb_results STATIC database.cpp)
target_link_libraries(wb_results PUBLIC wb_options PRIVATE wb_core SQLite::SQLite3)
