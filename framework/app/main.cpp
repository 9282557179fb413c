/// \file
/// Entry point of `bench`; everything happens in framework/app/cli.
#include "framework/app/cli.hpp"

int main(int argc, char** argv) { return wb::RunCli(argc, argv); }
