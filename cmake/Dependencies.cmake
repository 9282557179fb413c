# Every dependency comes from a Debian 12 package through an imported target; nothing is
# downloaded. scripts/setup.sh installs the packages.
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(OROCOS_KDL REQUIRED IMPORTED_TARGET orocos-kdl)
find_package(benchmark REQUIRED)
find_package(GTest REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

# The scenes need Bullet in double precision: fail at configure time otherwise.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_INCLUDES ${BULLET_INCLUDE_DIRS})
set(CMAKE_REQUIRED_DEFINITIONS ${BULLET_CFLAGS_OTHER})
check_cxx_source_compiles("
#include <LinearMath/btScalar.h>
static_assert(sizeof(btScalar) == sizeof(double), \"btScalar must be double\");
int main() { return 0; }" WB_BULLET_IS_DOUBLE)
unset(CMAKE_REQUIRED_INCLUDES)
unset(CMAKE_REQUIRED_DEFINITIONS)
if(NOT WB_BULLET_IS_DOUBLE)
  message(FATAL_ERROR "Bullet's btScalar is not double: install libbullet-dev and use the "
                      "bullet-float64 pkg-config module (scripts/setup.sh does).")
endif()
