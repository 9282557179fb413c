# The SQLite results database: schema, writer, typed reader (reader.hpp), merge. sqlite3 stays in the .cpp.
add_library(wb_results STATIC database.cpp reader.cpp)
target_link_libraries(wb_results PUBLIC wb_options PRIVATE wb_core SQLite::SQLite3 nlohmann_json::nlohmann_json)
