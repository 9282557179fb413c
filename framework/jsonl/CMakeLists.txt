# The JSON Lines contract of `bench decompose` (problem lines in, result lines out), shared by the
# CLI and the external-method runner. nlohmann_json stays inside the .cpp.
add_library(wb_jsonl STATIC problem_json.cpp)
# nlohmann_json is header-only and used inside the .cpp: the installed package needs none of it.
target_link_libraries(wb_jsonl PUBLIC wb_core PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
