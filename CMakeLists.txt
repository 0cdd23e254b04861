cmake_minimum_required(VERSION 3.18)
project(aeroqp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(AEROQP_BUILD_PYTHON "Build the pybind11 module aeroqp._core" ON)
option(AEROQP_BUILD_TESTS "Build the C++ tests" ON)
option(AEROQP_BUILD_BENCH "Build the C++ benchmarks" ON)
option(AEROQP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AEROQP_DEV_INPLACE "Place the built module in python/aeroqp for PYTHONPATH=python development" OFF)
set(AEROQP_MODULE_DIR "" CACHE PATH "If set, place the built module in this directory (sanitizer builds)")

# Eigen, cereal and proxsuite come from the cmeel wheels of the Python environment (see BUILD-NOTES).
find_package(Python COMPONENTS Interpreter Development.Module)
if(Python_Interpreter_FOUND)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
    OUTPUT_VARIABLE AEROQP_CMEEL_PREFIX
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  if(AEROQP_CMEEL_PREFIX)
    list(APPEND CMAKE_PREFIX_PATH "${AEROQP_CMEEL_PREFIX}")
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(proxsuite REQUIRED COMPONENTS proxsuite)

if(AEROQP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- the kernel: a plain C++ library, usable without Python -------------------------------------
# Code generation of the kernel and the module (GCC): their loops run over 1-64 elements (task rows, DOF),
# where the auto-vectorizer's versioning, peeling and epilogues cost more than they save, and alignment
# padding only adds code to fetch. Measured with GCC 12 at -O3 (2026-12-17): instructions per solve -6 %
# (bench_hqp uvms_eq_8 20.9k -> 19.7k, uvms_ineq_8 37.1k -> 35.0k), wall time 0.92-0.96x in bench_hqp and
# in the peers harness. Eigen's own SIMD (intrinsics) is unaffected.
set(AEROQP_CODEGEN_OPTIONS "")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(AEROQP_CODEGEN_OPTIONS -fno-tree-vectorize -falign-functions=1 -falign-loops=1 -falign-jumps=1
    -falign-labels=1)
endif()
file(GLOB_RECURSE AEROQP_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp")
add_library(aeroqp_core STATIC ${AEROQP_SOURCES})
add_library(aeroqp::core ALIAS aeroqp_core)
set_target_properties(aeroqp_core PROPERTIES EXPORT_NAME core OUTPUT_NAME aeroqp)
target_include_directories(aeroqp_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:include>)
# proxsuite is header-only and used only inside the library sources: not part of the exported interface.
target_link_libraries(aeroqp_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:proxsuite::proxsuite>)
target_compile_options(aeroqp_core PRIVATE -Wall -Wextra ${AEROQP_CODEGEN_OPTIONS})
if(AEROQP_SANITIZE)
  # Whatever uses a sanitized kernel, installed consumers included, compiles and links with the same
  # sanitizers: Eigen's allocator differs under __SANITIZE_ADDRESS__ (a matrix the kernel allocates and the
  # consumer's inline destructor frees is a bad free otherwise), and the runtimes must be linked.
  target_compile_options(aeroqp_core INTERFACE -fsanitize=address,undefined)
  target_link_options(aeroqp_core INTERFACE -fsanitize=address,undefined)
endif()

# ---- Python bindings -----------------------------------------------------------------------------
if(AEROQP_BUILD_PYTHON)
  find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c "import pybind11; print(pybind11.get_cmake_dir())"
    OUTPUT_VARIABLE AEROQP_PYBIND11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  find_package(pybind11 CONFIG REQUIRED HINTS "${AEROQP_PYBIND11_DIR}")
  file(GLOB AEROQP_BINDINGS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cpp")
  pybind11_add_module(_core ${AEROQP_BINDINGS})
  target_link_libraries(_core PRIVATE aeroqp_core)
  target_compile_options(_core PRIVATE ${AEROQP_CODEGEN_OPTIONS})
  if(SKBUILD)
    install(TARGETS _core LIBRARY DESTINATION . COMPONENT python)
  endif()
  if(AEROQP_MODULE_DIR)
    set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${AEROQP_MODULE_DIR}")
  elseif(AEROQP_DEV_INPLACE)
    set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/python/aeroqp")
  endif()
endif()

# ---- C++ tests and benchmarks: one executable per <dir>/<prefix>*.cpp, linked to the kernel ------------
function(aeroqp_add_programs dir prefix register_tests)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${prefix}*.cpp")
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE aeroqp_core)
    target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/${dir}")
    if(register_tests)
      add_test(NAME ${name} COMMAND ${name})
    endif()
  endforeach()
endfunction()

if(AEROQP_BUILD_TESTS)
  enable_testing()
  aeroqp_add_programs(cpp/tests test_ TRUE)
endif()
if(AEROQP_BUILD_BENCH)
  aeroqp_add_programs(bench/cpp bench_ FALSE)
endif()

# ---- installed CMake package: find_package(aeroqp) -> aeroqp::core -------------------------------
# Component "cpp": `cmake --install <build> --component cpp --prefix <prefix>`. The Python wheel installs
# only the "python" component (pyproject.toml), so the same build tree serves both.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS aeroqp_core EXPORT aeroqpTargets COMPONENT cpp
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY cpp/include/aeroqp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT cpp)
install(EXPORT aeroqpTargets NAMESPACE aeroqp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aeroqp COMPONENT cpp)
configure_package_config_file(cmake/aeroqpConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/aeroqpConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aeroqp)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/aeroqpConfigVersion.cmake"
  COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/aeroqpConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/aeroqpConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aeroqp COMPONENT cpp)
