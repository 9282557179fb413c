wb_add_gtest(database_test SOURCES database_test.cpp LIBS wb_results SQLite::SQLite3 nlohmann_json::nlohmann_json)
