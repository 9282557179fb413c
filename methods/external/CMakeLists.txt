# `external`: a method implemented by another program, spoken to over the JSON Lines contract of
# `bench decompose` (POSIX pipes, poll()); the SHA-256 of its files (Nettle, Debian nettle-dev)
# keys the cells.
add_library(wb_method_external STATIC child_process.cpp external_method.cpp)
target_link_libraries(wb_method_external PUBLIC wb_framework PRIVATE wb_jsonl nettle)
